#include "srq/services/dds/topics.hpp"

namespace srq::dds::topics {

Qos qosFor(const std::string& topic, int depth, const std::string& partition) {
  // Latched: values a late joiner needs at once (state, maps, plans, counters). Streams (clouds,
  // images) stay volatile: a late joiner waits for the next frame instead of megabytes of past.
  const bool latched = topic == kEgoState || topic == kVisibility || topic == kCostmap ||
                       topic == kSpeedLimits || topic == kSpeedProfile || topic == kStatus ||
                       topic == kRoute;
  Qos q = latched ? Qos::latched(depth) : Qos::standard(depth);
  if (!partition.empty()) {
    q.partition(partition);
  }
  return q;
}

Qos sensorInputQos(int depth, const std::string& partition, bool reliable) {
  Qos q = reliable ? Qos::standard(depth) : Qos::sensorData(depth);
  if (!partition.empty()) {
    q.partition(partition);
  }
  return q;
}

}  // namespace srq::dds::topics
