#include "srq/services/dds/qos.hpp"

#include "srq/base/errors.hpp"

namespace srq::dds {

Qos::Qos() : qos_(dds_create_qos()) {}

Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_.get(), other.get()); }

Qos& Qos::operator=(const Qos& other) {
  if (this != &other) {
    dds_copy_qos(qos_.get(), other.get());
  }
  return *this;
}

Qos Qos::standard(std::int32_t depth) {
  Qos q;
  q.reliable().keepLast(depth).xcdr1().volatileDurability();
  return q;
}

Qos Qos::latched(std::int32_t depth) {
  Qos q = standard(depth);
  q.transientLocal();
  return q;
}

Qos Qos::sensorData(std::int32_t depth) {
  Qos q;
  q.bestEffort().keepLast(depth).xcdr1().volatileDurability();
  return q;
}

Qos& Qos::reliable(std::int64_t max_blocking_ms) {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking_ms));
  return *this;
}

Qos& Qos::bestEffort() {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

Qos& Qos::keepLast(std::int32_t depth) {
  if (depth < 1) {
    throw InvalidArgument("Qos::keepLast: depth must be >= 1, got " + std::to_string(depth));
  }
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::keepAll() {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}

Qos& Qos::transientLocal() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}

Qos& Qos::volatileDurability() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_VOLATILE);
  return *this;
}

Qos& Qos::xcdr1() {
  const dds_data_representation_id_t repr = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos_.get(), 1, &repr);
  return *this;
}

Qos& Qos::partition(const std::string& name) {
  dds_qset_partition1(qos_.get(), name.c_str());
  return *this;
}

}  // namespace srq::dds
