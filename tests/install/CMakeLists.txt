# The installed package works for a downstream project (find_package(srq), srq::risk). Not in the
# sanitizer build: its libraries need the sanitizer runtime in every consumer.
if(NOT SRQ_SANITIZE)
  add_test(NAME install.find_package_consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${SRQ_SOURCE_DIR}
                   ${CMAKE_CXX_COMPILER})
  set_tests_properties(install.find_package_consumer PROPERTIES LABELS install TIMEOUT 600)
endif()
