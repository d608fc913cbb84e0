// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whole-file reads and the one writer every output goes through. A regular file is written
// atomically: a temporary file beside the target, every write checked, fsync, rename over the
// target, fsync of the folder; so a crash or a full disk never leaves a half-written file under
// the target's name, and a write that fails says so (the errno reason) instead of "wrote". A
// target that exists and is not a regular file (a terminal, a pipe, /dev/null, /dev/full) is
// written in place, every write checked, never replaced by a file.

#include <string>
#include <string_view>
#include <vector>

namespace imuwb::io {

// Throws std::runtime_error naming the path and the reason.
std::string readWholeFile(const std::string& path);
void writeFileAtomically(const std::string& path, std::string_view contents);

// Throws std::runtime_error when `output` is the same file as one of `inputs` (same device and
// inode, whatever the spelling of the path), so that writing it cannot destroy its input.
void refuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace imuwb::io
