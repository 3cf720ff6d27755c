#pragma once
// A DDS domain participant. The domain's transport settings come from CYCLONEDDS_URI (the repo
// ships services/config/cyclonedds-loopback.xml for single-host runs).

#include <cstdint>
#include <optional>

#include "srq/services/dds/entity.hpp"

namespace srq::dds {

class Participant {
 public:
  /// Joins domain_id (nullopt: Cyclone's default domain, 0 unless the config says otherwise).
  /// @throws IoError if the participant cannot be created (bad CYCLONEDDS_URI, no free
  /// participant index, domain id out of range).
  explicit Participant(std::optional<std::uint32_t> domain_id = std::nullopt);

  dds_entity_t handle() const { return entity_.handle(); }
  /// The domain id actually joined.
  std::uint32_t domainId() const;

 private:
  Entity entity_;
};

}  // namespace srq::dds
