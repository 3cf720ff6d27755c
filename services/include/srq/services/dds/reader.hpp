#pragma once
// A typed data reader. Samples are taken on loan and handed to a callback as const references to
// the generated C struct; the loan is returned before take() returns (even if the callback
// throws), so no DDS memory escapes.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "srq/services/dds/qos.hpp"
#include "srq/services/dds/topic.hpp"

namespace srq::dds {

/// What a reader knows about one sample besides its data.
struct SampleInfo {
  std::int64_t source_timestamp_ns = 0;  ///< [ns] writer's clock at write()
};

template <typename T>
class Reader {
 public:
  /// @throws IoError naming the topic.
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : topic_(topic.name()),
        reader_(dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr),
                "create reader on '" + topic_ + "'"),
        // Triggers while any not-yet-taken sample (data or instance-state change) is present.
        condition_(dds_create_readcondition(reader_.handle(), DDS_ANY_STATE),
                   "create read condition on '" + topic_ + "'") {}

  /// Takes everything available (in batches of kBatch) and calls f(const T&, const SampleInfo&)
  /// for every valid sample, oldest first. Returns the number of valid samples.
  /// @throws IoError on a DDS failure; exceptions from f propagate after the loan is returned.
  template <typename F>
  std::size_t take(F&& f) {
    std::size_t valid = 0;
    for (;;) {
      std::array<void*, kBatch> samples{};
      std::array<dds_sample_info_t, kBatch> infos{};
      const dds_return_t n =
          check(dds_take(reader_.handle(), samples.data(), infos.data(), kBatch, kBatch),
                "take from '" + topic_ + "'");
      if (n == 0) {
        return valid;
      }
      Loan loan{reader_.handle(), samples.data(), n};
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[static_cast<std::size_t>(i)].valid_data) {
          continue;  // instance-state change only (a writer went away)
        }
        const auto& si = infos[static_cast<std::size_t>(i)];
        ++valid;
        f(*static_cast<const T*>(samples[static_cast<std::size_t>(i)]),
          SampleInfo{si.source_timestamp});
      }
      if (n < static_cast<dds_return_t>(kBatch)) {
        return valid;
      }
    }
  }

  /// Writers currently matched.
  std::size_t matchedWriters() const {
    dds_subscription_matched_status_t st{};
    check(dds_get_subscription_matched_status(reader_.handle(), &st),
          "matched status of reader '" + topic_ + "'");
    return st.current_count;
  }
  /// Polls until at least n writers are matched. @returns false on timeout.
  bool waitForWriters(std::size_t n, std::chrono::milliseconds timeout) const;

  const std::string& topicName() const { return topic_; }
  /// The read condition a WaitSet attaches.
  dds_entity_t conditionHandle() const { return condition_.handle(); }

 private:
  static constexpr std::size_t kBatch = 16;
  // An aggregate scope guard (brace-initialised where the loan is taken, never copied).
  struct Loan {  // NOLINT(cppcoreguidelines-special-member-functions)
    dds_entity_t reader;
    void** buf;
    dds_return_t n;
    ~Loan() { dds_return_loan(reader, buf, n); }
  };
  std::string topic_;
  Entity reader_;
  Entity condition_;
};

template <typename T>
bool Reader<T>::waitForWriters(std::size_t n, std::chrono::milliseconds timeout) const {
  return pollUntil([&] { return matchedWriters() >= n; }, timeout);
}

}  // namespace srq::dds
