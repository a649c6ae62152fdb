# Transport integration: real DDS participants (in-process pairs, separate processes, and two
# network namespaces joined by a veth pair). LABELS integration.
teleop_add_gtest(test_transport_delivery SOURCES test_delivery.cpp LIBS teleop::transport LABELS integration TIMEOUT 90)
teleop_add_gtest(test_transport_events SOURCES test_events.cpp LIBS teleop::transport LABELS integration TIMEOUT 90)
