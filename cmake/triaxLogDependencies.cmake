# What the log readers link: the decompressors of bag and MCAP chunks (bz2, lz4, zstd),
# SQLite for rosbag2's .db3 files and yaml-cpp for its metadata.yaml. Included by the build,
# the fuzz build and the installed package config, so that all three find the same targets.
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
set(TRIAX_LOG_LIBRARIES BZip2::BZip2 SQLite::SQLite3 yaml-cpp PkgConfig::LZ4 PkgConfig::ZSTD)
