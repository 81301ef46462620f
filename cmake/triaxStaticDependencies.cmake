# The command line's C and C++ dependencies as static archives, where the system has them.
#
# Linked as shared libraries, Ceres' dependencies (glog, gflags, SuiteSparse, LAPACK, BLAS
# and the Fortran runtime) and the log readers' (bz2, SQLite, yaml-cpp, lz4, zstd) are 30
# libraries to map and relocate at every start: 5-7 ms of a `triax` run on this virtual
# machine, more than a small file's whole fit. From their archives the start is 3 ms.
# libstdc++, libgcc_s and libc stay shared (as do fmt, METIS and libunwind, which Debian
# ships shared only, or built without -fPIC): one C++ runtime in the process.
#
# triax_static_dependencies(OUT) sets OUT to the archives, in a group, after the triax
# layers' own (so that every reference is resolved in them), or to nothing when one is
# missing or a program linked from them fails (then the command line links as the tests
# do). Only the command line links this way: the Python module is a shared object, and
# archives need not be position independent.

function(triax_static_dependencies out)
  set(${out} "" PARENT_SCOPE)
  # Each archive by its file name: in the system's library folders, or in the compiler's
  # own (the Fortran, quadmath and OpenMP runtimes).
  set(names ceres glog gflags spqr cholmod amd camd ccolamd colamd suitesparseconfig cxsparse lapack f77blas atlas
            blas gfortran quadmath gomp bz2 sqlite3 yaml-cpp lz4 zstd)
  set(archives "")
  foreach(name IN LISTS names)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${name}.a OUTPUT_VARIABLE from_compiler
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    find_library(TRIAX_STATIC_${name} NAMES lib${name}.a HINTS ${CMAKE_LIBRARY_ARCHITECTURE})
    if(TRIAX_STATIC_${name})
      list(APPEND archives ${TRIAX_STATIC_${name}})
    elseif(IS_ABSOLUTE "${from_compiler}" AND EXISTS "${from_compiler}")
      list(APPEND archives ${from_compiler})
    elseif(name STREQUAL "f77blas" OR name STREQUAL "atlas")
      # ATLAS's: only where ATLAS is the BLAS.
    else()
      message(STATUS "triax: no lib${name}.a: the command line links its dependencies as shared libraries")
      return()
    endif()
  endforeach()
  # Shared-only here: METIS (SuiteSparse's orderings) and libunwind (glog's stack traces).
  set(shared "")
  # (Debian's METIS has no development link, only its versioned library.)
  find_library(TRIAX_SHARED_metis NAMES metis libmetis.so.5)
  find_library(TRIAX_SHARED_unwind NAMES unwind libunwind.so.8)
  foreach(name metis unwind)
    if(TRIAX_SHARED_${name})
      list(APPEND shared ${TRIAX_SHARED_${name}})
    endif()
  endforeach()
  set(link -Wl,--start-group ${archives} -Wl,--end-group ${shared} Threads::Threads ${CMAKE_DL_LIBS} m)

  # A program that reaches as far into Ceres as the fits do (its solvers, their covariance
  # and loss functions, glog) and calls each log library, linked from the archives.
  set(dir ${CMAKE_BINARY_DIR}/static_dependencies_check)
  file(WRITE ${dir}/check.cpp [=[
#include <bzlib.h>
#include <ceres/ceres.h>
#include <lz4.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>
struct Residual {
  template <class T> bool operator()(const T* x, T* r) const { r[0] = x[0] - T(1); return true; }
};
int main() {
  double x = 0;
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 1, 1>(new Residual), new ceres::HuberLoss(1), &x);
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ceres::Covariance covariance({});
  std::vector<std::pair<const double*, const double*>> blocks = {{&x, &x}};
  covariance.Compute(blocks, &problem);
  unsigned int n = 0;
  BZ2_bzBuffToBuffDecompress(nullptr, &n, nullptr, 0, 0, 0);
  LZ4_decompress_safe(nullptr, nullptr, 0, 0);
  sqlite3_libversion();
  ZSTD_versionNumber();
  return YAML::Load("a: 1")["a"].as<int>() == 1 && summary.IsSolutionUsable() ? 0 : 1;
}
]=])
  try_compile(linked ${dir}/build SOURCES ${dir}/check.cpp
              LINK_LIBRARIES ${link} Ceres::ceres yaml-cpp SQLite::SQLite3
              CMAKE_FLAGS -DCMAKE_CXX_STANDARD=20
              LINK_OPTIONS -Wl,--as-needed
              OUTPUT_VARIABLE log)
  if(NOT linked)
    message(STATUS "triax: a program linked from the static archives failed: the command line links its dependencies "
                   "as shared libraries")
    file(WRITE ${dir}/link.log "${log}")
    return()
  endif()
  message(STATUS "triax: the command line links Ceres' and the log readers' dependencies from their archives")
  set(${out} ${link} PARENT_SCOPE)
endfunction()
