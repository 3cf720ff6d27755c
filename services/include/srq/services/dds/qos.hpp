#pragma once
// A QoS builder over dds_qos_t. srq's defaults for every topic: RELIABLE,
// KEEP_LAST, XCDR1 data representation (what ROS 2's rmw_cyclonedds uses for @final types); the
// readers of sensor inputs use sensorData() instead.

#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <string>

namespace srq::dds {

class Qos {
 public:
  /// Cyclone's defaults (nothing set).
  Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&&) noexcept = default;
  Qos& operator=(Qos&&) noexcept = default;
  ~Qos() = default;

  /// srq's standard QoS: RELIABLE (max blocking 1 s), KEEP_LAST depth, XCDR1, VOLATILE.
  static Qos standard(std::int32_t depth);
  /// standard(depth) plus TRANSIENT_LOCAL: a late joiner gets the last `depth` samples.
  static Qos latched(std::int32_t depth);
  /// The readers of sensor inputs: BEST_EFFORT, KEEP_LAST depth, XCDR1, VOLATILE. DDS matches a
  /// reader whose requested QoS is no stronger than the writer's offer, so this reader matches
  /// both ROS 2 sensor-data writers (BEST_EFFORT, VOLATILE) and RELIABLE / TRANSIENT_LOCAL ones;
  /// a RELIABLE reader never matches a BEST_EFFORT writer.
  static Qos sensorData(std::int32_t depth);

  /// RELIABLE; write() blocks at most max_blocking_ms [ms] when the writer history is full.
  Qos& reliable(std::int64_t max_blocking_ms = 1000);
  Qos& bestEffort();
  /// KEEP_LAST with the given depth [samples], >= 1.
  Qos& keepLast(std::int32_t depth);
  Qos& keepAll();
  Qos& transientLocal();
  Qos& volatileDurability();
  /// Data representation XCDR1 only.
  Qos& xcdr1();
  /// A single partition name (tests isolate themselves with one).
  Qos& partition(const std::string& name);

  const dds_qos_t* get() const { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

}  // namespace srq::dds
