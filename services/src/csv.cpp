#include "srq/services/csv.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace srq::services {

std::string formatRoundTrip(double x) {
  if (std::isnan(x)) {
    return "nan";
  }
  if (std::isinf(x)) {
    return x > 0.0 ? "inf" : "-inf";
  }
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return {buf.data(), result.ptr};
}

std::string csvLine(std::initializer_list<CsvCell> cells) {
  std::string line;
  bool first = true;
  for (const CsvCell& cell : cells) {
    if (!first) {
      line += ',';
    }
    first = false;
    if (const auto* d = std::get_if<double>(&cell)) {
      line += formatRoundTrip(*d);
    } else if (const auto* i = std::get_if<long long>(&cell)) {
      line += std::to_string(*i);
    } else {
      line += std::get<std::string_view>(cell);
    }
  }
  line += '\n';
  return line;
}

}  // namespace srq::services
