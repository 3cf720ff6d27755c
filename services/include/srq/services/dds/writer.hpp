#pragma once
// A typed data writer. write() serialises the sample immediately, so the C struct may point into
// storage the caller owns (see the *Message holders in srq/services/dds/convert.hpp).

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

#include "srq/services/dds/qos.hpp"
#include "srq/services/dds/topic.hpp"

namespace srq::dds {

template <typename T>
class Writer {
 public:
  /// @throws IoError naming the topic.
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : topic_(topic.name()),
        writer_(dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr),
                "create writer on '" + topic_ + "'") {}

  /// @throws IoError naming the topic (e.g. RELIABLE history full past max blocking time).
  void write(const T& sample) {
    check(dds_write(writer_.handle(), &sample), "write to '" + topic_ + "'");
  }

  /// Readers currently matched.
  std::size_t matchedReaders() const {
    dds_publication_matched_status_t st{};
    check(dds_get_publication_matched_status(writer_.handle(), &st),
          "matched status of writer '" + topic_ + "'");
    return st.current_count;
  }
  /// Polls until at least n readers are matched. @returns false on timeout.
  bool waitForReaders(std::size_t n, std::chrono::milliseconds timeout) const {
    return pollUntil([&] { return matchedReaders() >= n; }, timeout);
  }
  /// Blocks until every matched reliable reader acknowledged all data, or timeout.
  /// @returns false on timeout.
  bool waitForAcks(std::chrono::milliseconds timeout) const {
    return dds_wait_for_acks(writer_.handle(), DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
  }

  const std::string& topicName() const { return topic_; }

 private:
  std::string topic_;
  Entity writer_;
};

/// A topic a service only writes, with its one writer: the pair a service's every output needs,
/// made from the topic's name so that a writer cannot be put on the wrong topic and the topic
/// lives exactly as long as its writer.
template <typename T>
class Publication {
 public:
  /// @throws IoError naming the topic.
  Publication(const Participant& participant, const std::string& name, const Qos& qos)
      : topic_(participant, name), writer_(participant, topic_, qos) {}

  /// @throws IoError naming the topic (see Writer::write).
  void write(const T& sample) { writer_.write(sample); }

 private:
  Topic<T> topic_;
  Writer<T> writer_;
};

}  // namespace srq::dds
