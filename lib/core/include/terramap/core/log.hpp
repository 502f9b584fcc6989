#pragma once
// One replaceable log sink. Algorithms may report through it; by default it discards.
#include <functional>
#include <string>

namespace terramap {

enum class LogLevel { kDebug, kInfo, kWarn };
using LogSink = std::function<void(LogLevel, const std::string&)>;

/// Replaces the process-wide sink (apps install one that prints to stderr).
void setLogSink(LogSink sink);
void log(LogLevel level, const std::string& msg);

}  // namespace terramap
