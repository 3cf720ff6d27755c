#pragma once
// CSV output with round-trip precision: every number is printed as the shortest decimal that
// reads back to the same double (std::to_chars), so a consumer that recomputes a column from
// another (g(s) from s, say) sees exactly the values srq used.

#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>
#include <variant>

namespace srq::services {

/// The shortest decimal form of x that parses back to x ("nan", "inf", "-inf" when not finite).
std::string formatRoundTrip(double x);

/// One CSV cell: a number (printed with formatRoundTrip) or text (printed as is; callers keep
/// commas and newlines out of it).
using CsvCell = std::variant<double, long long, std::string_view>;

/// Joins cells with ',' and ends the line with '\n'.
std::string csvLine(std::initializer_list<CsvCell> cells);

}  // namespace srq::services
