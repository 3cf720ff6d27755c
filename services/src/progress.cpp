#include "srq/services/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ostream>

#include "srq/base/format.hpp"

namespace srq::services {

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    return "--:--";
  }
  const long total = std::lround(seconds);
  const long h = total / 3600;
  const long m = (total / 60) % 60;
  const long s = total % 60;
  return h > 0 ? formatted("%ld:%02ld:%02ld", h, m, s) : formatted("%ld:%02ld", m, s);
}

std::string formatProgressBar(std::size_t done, std::size_t total, double elapsed_s,
                              int bar_width) {
  const double frac =
      total == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
  const int filled = static_cast<int>(std::floor(frac * bar_width + 1e-9));
  std::string bar = "[";
  bar.append(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(bar_width - filled), '-');
  bar += "]";
  const double rate = (done > 0 && elapsed_s > 0.0) ? static_cast<double>(done) / elapsed_s : NAN;
  const double remaining =
      std::isfinite(rate) ? static_cast<double>(total - std::min(done, total)) / rate : NAN;
  const int digits = static_cast<int>(std::to_string(total).size());
  if (std::isfinite(rate)) {
    return bar + formatted(" %*zu/%zu frames  %.1f fps  ETA %s", digits, done, total, rate,
                           formatDuration(remaining).c_str());
  }
  return bar + formatted(" %*zu/%zu frames  -- fps  ETA --:--", digits, done, total);
}

Progress::Progress(std::size_t total, std::ostream& out, bool interactive)
    : total_(total),
      out_(out),
      interactive_(interactive),
      start_(std::chrono::steady_clock::now()) {
  if (interactive_) {
    redraw();
  }
}

void Progress::redraw() {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  out_ << "\r" << formatProgressBar(done_, total_, elapsed) << "\033[K" << std::flush;
  bar_drawn_ = true;
}

void Progress::update(std::size_t done, const std::string& line) {
  done_ = done;
  if (interactive_) {
    redraw();
  } else {
    out_ << line << "\n" << std::flush;
  }
}

void Progress::message(const std::string& line) {
  if (interactive_ && bar_drawn_) {
    out_ << "\r\033[K" << line << "\n";
    redraw();
  } else {
    out_ << line << "\n" << std::flush;
  }
}

void Progress::finish() {
  if (interactive_ && bar_drawn_) {
    out_ << "\n" << std::flush;
    bar_drawn_ = false;
  }
}

bool Progress::isTerminal(int fd) {
  if (isatty(fd) == 0) {
    return false;
  }
  const char* term = std::getenv("TERM");
  return term == nullptr || std::strcmp(term, "dumb") != 0;
}

}  // namespace srq::services
