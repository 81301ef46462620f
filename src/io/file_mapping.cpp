#include "triax/io/file_mapping.hpp"

#include <atomic>

#include "file_blocks.hpp"

namespace triax::io {
namespace {

std::atomic<bool> allowed{false};
std::atomic<const char*> being_mapped{nullptr};

}  // namespace

void allow_file_mapping(bool allow) { allowed.store(allow); }
bool file_mapping_allowed() { return allowed.load(); }
const char* file_being_mapped() { return being_mapped.load(); }

namespace detail {
void set_file_being_mapped(const char* path) { being_mapped.store(path); }
}  // namespace detail

}  // namespace triax::io
