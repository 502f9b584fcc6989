#include "terramap/core/log.hpp"

#include <mutex>

namespace terramap {
namespace {
std::mutex g_mutex;
LogSink g_sink;
}  // namespace

void setLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_sink = std::move(sink);
}

void log(LogLevel level, const std::string& msg) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_sink) g_sink(level, msg);
}

}  // namespace terramap
