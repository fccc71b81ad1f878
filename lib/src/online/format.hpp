// printf-style formatting into a std::string for the module's one-line descriptions, with the
// compiler checking every format against its arguments.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace radcal::online::internal {

__attribute__((format(printf, 1, 2))) inline std::string Format(const char* format, ...) {
  char buffer[512];
  std::va_list arguments;
  va_start(arguments, format);
  std::vsnprintf(buffer, sizeof(buffer), format, arguments);
  va_end(arguments);
  return buffer;
}

}  // namespace radcal::online::internal
