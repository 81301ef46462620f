// Whether text files are read through a mapping of the file into memory instead of copies of
// its blocks: the kernel's copy was a tenth of a large file's read, and the copies' buffers
// are megabytes of fresh pages. Off unless a program allows it: a mapped file that shrinks
// while it is read raises SIGBUS at the next access to what it lost, and only a program that
// handles that signal should map (the command line does: it names the file and exits).
#pragma once

namespace triax::io {

void allow_file_mapping(bool allow);
bool file_mapping_allowed();

// The path of the file mapped now (for a SIGBUS handler: async-signal-safe to read), or null.
const char* file_being_mapped();

}  // namespace triax::io
