#pragma once
/// @file source_dir.h
/// The source tree the tests, benchmarks and fuzz harnesses read the shipped files from (models/,
/// config/). The path lives in one translation unit (source_dir.cpp): as a -D on every test it
/// made a build in another folder — CI's fresh clone — miss the compiler cache for all of them.

namespace teleloco::test {

/// The absolute path of the source tree this build was configured from.
const char* sourceDir();

}  // namespace teleloco::test
