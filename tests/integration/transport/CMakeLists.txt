# Transport integration: real DDS participants (in-process pairs, separate processes, and two
# network namespaces joined by a veth pair). LABELS integration.
teleop_add_gtest(test_transport_delivery SOURCES test_delivery.cpp LIBS teleop::transport teleop::test_alloc LABELS integration TIMEOUT 90)
teleop_add_gtest(test_transport_events SOURCES test_events.cpp LIBS teleop::transport LABELS integration TIMEOUT 90)

add_executable(transport_netns_peer netns_peer.cpp)
target_link_libraries(transport_netns_peer PRIVATE teleop::transport CLI11::CLI11)
teleop_warnings(transport_netns_peer)
teleop_add_gtest(test_transport_two_hosts SOURCES test_two_hosts.cpp LIBS teleop::transport LABELS integration TIMEOUT 90)
target_compile_definitions(test_transport_two_hosts PRIVATE TELEOP_NETNS_PEER="$<TARGET_FILE:transport_netns_peer>")
add_dependencies(test_transport_two_hosts transport_netns_peer)

teleop_add_gtest(test_transport_ping_cli SOURCES test_ping_cli.cpp LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 90)
target_compile_definitions(test_transport_ping_cli PRIVATE TELEOP_PING_EXE="$<TARGET_FILE:teleop_ping>")
add_dependencies(test_transport_ping_cli teleop_ping)

# teleop_clock: the NTP-style offset estimate over DDS finds a known artificial offset.
if(TARGET teleop_clock AND TARGET teleop_delay_app)
  add_test(NAME TeleopClock.FindsAKnownOffsetWithinItsUncertaintyAcrossVendors
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_clock.sh $<TARGET_FILE:teleop_clock>
            $<TARGET_FILE:teleop_delay_app> ${PROJECT_SOURCE_DIR}/deploy/profiles/dissertation.yaml)
  set_tests_properties(TeleopClock.FindsAKnownOffsetWithinItsUncertaintyAcrossVendors PROPERTIES
    LABELS integration TIMEOUT 120)
endif()
