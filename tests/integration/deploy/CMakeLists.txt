# Deployment tests: DDS Security across vendors, the compose cycle.
if(TARGET teleop_ping)
  add_test(NAME Deploy.SecurityRefusesParticipantsWithoutValidCredentials
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh $<TARGET_FILE:teleop_ping>
            ${PROJECT_SOURCE_DIR}/deploy/security/make-security.sh)
  set_tests_properties(Deploy.SecurityRefusesParticipantsWithoutValidCredentials PROPERTIES
    LABELS "integration;security" TIMEOUT 180 RUN_SERIAL TRUE)
endif()
