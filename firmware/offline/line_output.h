#pragma once
/// @file line_output.h
/// Line-oriented output shared by the subcommands that answer one line per input line.

#include <cstddef>
#include <string>
#include <string_view>

namespace teleloco::cli {

/// Writes one answer line and flushes it, so that a program driving the tool line by line gets
/// each answer before it sends the next line. False, with a message, if stdout failed.
bool writeLine(std::string_view prefix, const std::string& line);

/// The exit code at the end of a line-by-line run: reports a read error or how many lines were
/// rejected (each was already reported on its own).
int finishLines(std::string_view prefix, std::size_t rejected);

}  // namespace teleloco::cli
