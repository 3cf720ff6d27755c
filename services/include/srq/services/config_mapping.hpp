#pragma once
// The `mapping:` section of the srq YAML config -> mapping::MappingOptions.

#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::config {

/// Reads `mapping:` (children preprocess, octomap, visibility) into `out`; absent keys keep their
/// defaults. Calls sec.finish() on every section.
/// @throws ConfigError naming file and key path for an unknown key, a wrong type, or options that
///         fail MappingOptions::IsValid()
void readMappingOptions(Section& sec, mapping::MappingOptions& out);

}  // namespace srq::config
