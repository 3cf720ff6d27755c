# srq_idl: ROS 2-compatible DDS types (builtin_interfaces, std_msgs, geometry_msgs, sensor_msgs,
# nav_msgs, grid_map_msgs) and srq's own messages (srq_msgs), generated to C by Cyclone DDS idlc
# (hence LANGUAGES C in the top-level project). Type names follow rmw_cyclonedds:
# <pkg>::msg::dds_::<Name>_, @final.
find_package(CycloneDDS REQUIRED)

set(SRQ_IDL_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/builtin_interfaces.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/std_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/sensor_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/nav_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/grid_map_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/srq_msgs.idl
)
# The generated target is an INTERFACE library carrying the .c files; compile them once into the
# static srq_idl instead of into every consumer.
idlc_generate(TARGET srq_idl_generated FILES ${SRQ_IDL_FILES} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
              DEFAULT_EXTENSIBILITY final)

add_library(srq_idl STATIC)
target_link_libraries(srq_idl PRIVATE srq_idl_generated PUBLIC CycloneDDS::ddsc)
# Generated code is third-party-style C: SYSTEM include, no -Werror on it.
target_include_directories(srq_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(srq_idl srq_idl_generated_generate)
