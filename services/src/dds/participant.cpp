#include "srq/services/dds/participant.hpp"

#include <string>

namespace srq::dds {

Participant::Participant(std::optional<std::uint32_t> domain_id)
    : entity_(dds_create_participant(
                  domain_id ? static_cast<dds_domainid_t>(*domain_id) : DDS_DOMAIN_DEFAULT, nullptr,
                  nullptr),
              "create participant on domain " +
                  (domain_id ? std::to_string(*domain_id) : std::string("default")) +
                  " (check CYCLONEDDS_URI)") {}

std::uint32_t Participant::domainId() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(entity_.handle(), &id), "domain id of participant");
  return id;
}

}  // namespace srq::dds
