#pragma once
// OpenCV logs warnings and notes (an unreadable or unwritable file, its parallel backend, ...)
// straight to stderr as "[ WARN:0@...]" lines; srq reports those failures itself, as errors
// naming the file, so only OpenCV's errors stay on, unless the user asks for more with
// OPENCV_LOG_LEVEL. No OpenCV header here: the setting is made inside srq_mapping.

namespace srq::mapping {

/// Sets OpenCV's log level to errors only (unless OPENCV_LOG_LEVEL is set). Process-wide and
/// idempotent: call it at start-up of a file that uses OpenCV and again before OpenCV calls
/// (a static initialiser of a static library runs only when its object is linked).
/// @returns true, so that a file can call it from a namespace-scope initialiser.
bool quietOpenCvLogging();

}  // namespace srq::mapping
