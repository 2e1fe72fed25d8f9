/// \file
/// The run log: lines to the console and to log.txt (flushed per line, so `tail -f` follows a
/// run and a killed run keeps what it said), a status line on a terminal overwritten in place.
#pragma once

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>

namespace ejecta::io {

class Log {
 public:
  Log(std::ostream& console, const std::filesystem::path& file, bool quiet)
      : console_(console), file_(file), quiet_(quiet) {}
  /// always = false: the console only when not quiet (log.txt always).
  void line(const std::string& s, bool always = true) {
    if (always || !quiet_) console_ << s << '\n' << std::flush;
    file_ << s << '\n' << std::flush;
  }
  void status(const std::string& s) {  // terminal only, overwritten in place
    if (!quiet_) console_ << '\r' << s << "\033[K" << std::flush;
  }
  /// Ends the status line (the next line starts below it).
  void endStatus() {
    if (!quiet_) console_ << '\n';
  }

 private:
  std::ostream& console_;
  std::ofstream file_;
  bool quiet_;
};

/// printf-style formatting of one number.
std::string fmt(const char* f, double v);
/// "12.3 s", "4.5 min", "1.25 h"; "--" when not finite.
std::string duration(double s);

}  // namespace ejecta::io
