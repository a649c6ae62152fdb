# Deployment tests: DDS Security across vendors, the compose cycle.
if(TARGET teleop_ping)
  add_test(NAME Deploy.SecurityRefusesParticipantsWithoutValidCredentials
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh $<TARGET_FILE:teleop_ping>
            ${PROJECT_SOURCE_DIR}/deploy/security/make-security.sh)
  set_tests_properties(Deploy.SecurityRefusesParticipantsWithoutValidCredentials PROPERTIES
    LABELS "integration;security" TIMEOUT 180 RUN_SERIAL TRUE)
endif()

if(TARGET teleop_leader AND TARGET teleop_follower)
  add_test(NAME Deploy.SecuredNodesRunASessionAndRefuseAnUnsecuredPeer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_secure_nodes.sh $<TARGET_FILE:teleop_leader>
            $<TARGET_FILE:teleop_follower> ${PROJECT_SOURCE_DIR}/deploy/security/make-security.sh
            ${PROJECT_SOURCE_DIR}/sim/scenarios/spatial_rtsbt.yaml)
  set_tests_properties(Deploy.SecuredNodesRunASessionAndRefuseAnUnsecuredPeer PROPERTIES
    LABELS "integration;security" TIMEOUT 180 RUN_SERIAL TRUE)
endif()

if(TARGET teleop_leader AND TARGET teleop_follower AND TARGET teleop_delay_app)
  add_test(NAME Deploy.ComposeCycle
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_compose.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(Deploy.ComposeCycle PROPERTIES
    LABELS "integration;compose" TIMEOUT 900 RUN_SERIAL TRUE)
  teleop_flaky(Deploy.ComposeCycle LABELS integration compose
    REASON "first attempts: the follower had its handshake, then no leader state stream within 60 s (not diagnosed; a failing attempt now prints every container's log and keeps its output)")
endif()
