#pragma once
// Progress of a long batch job (`srq process`): a one-line bar on a terminal, plain lines
// otherwise (logs, CI, pipes).

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace srq::services {

/// The bar text for `done` of `total` items after `elapsed_s` seconds, for example
/// "[########------------]  4/10 frames  2.5 fps  ETA 0:02". Rate = done / elapsed_s [1/s];
/// the remaining time is (total - done) / rate, "--:--" while the rate is unknown (done == 0).
/// `bar_width` is the number of cells between the brackets.
std::string formatProgressBar(std::size_t done, std::size_t total, double elapsed_s,
                              int bar_width = 24);

/// Remaining time as "m:ss" (or "h:mm:ss" from one hour); "--:--" for a negative or non-finite
/// input.
std::string formatDuration(double seconds);

/// Writes progress to a stream. On a terminal the bar is redrawn in place ("\r" + clear to end of
/// line) and messages are printed above it; otherwise every update is one plain line.
class Progress {
 public:
  /// @param interactive draw a bar (true for a TTY); see isTerminal().
  Progress(std::size_t total, std::ostream& out, bool interactive);

  /// `done` items finished; `line` describes the last one (printed as its own line when not
  /// interactive, e.g. "frame 3/10 stamp 12.300 s: 45 ms").
  void update(std::size_t done, const std::string& line);
  /// A message that must stay visible (an error, a warning): printed on its own line.
  void message(const std::string& line);
  /// Ends the bar line (interactive) so later output starts on a fresh line.
  void finish();

  /// Whether the file descriptor is a terminal (isatty) and TERM is not "dumb".
  static bool isTerminal(int fd);

 private:
  void redraw();

  std::size_t total_;
  std::size_t done_ = 0;
  std::ostream& out_;
  bool interactive_;
  bool bar_drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace srq::services
