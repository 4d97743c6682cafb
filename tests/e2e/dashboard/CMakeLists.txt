# The dashboard in a real browser: node drives Debian's headless Chromium (playwright-core,
# installed by `npm ci` here; scripts/setup.sh runs it) against aura-host --http.
if(NOT TARGET aura-host)
  return()
endif()
find_program(AURA_NODE node)
if(NOT AURA_NODE)
  message(STATUS "e2e dashboard test: node not found; scripts/setup.sh installs nodejs")
  return()
endif()
# The UR scenario runs aura-host against the fake controller of tests/unit/action.
set(fake_ur "")
if(TARGET fake_ur_controller)
  set(fake_ur $<TARGET_FILE:fake_ur_controller>)
endif()
add_test(NAME e2e_dashboard
         COMMAND ${AURA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs $<TARGET_FILE:aura-host>
                 ${PROJECT_SOURCE_DIR}/tasks/hand_layup ${CMAKE_CURRENT_BINARY_DIR}/out ${fake_ur})
set_tests_properties(e2e_dashboard PROPERTIES LABELS e2e TIMEOUT 240 SKIP_RETURN_CODE 77)

# The site dashboard (aura-site) against a broker the script starts (mosquitto, mosquitto_pub).
if(TARGET aura-site)
  add_test(NAME e2e_site_dashboard
           COMMAND ${AURA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/site.test.mjs $<TARGET_FILE:aura-site>
                   ${CMAKE_CURRENT_BINARY_DIR}/site-out)
  set_tests_properties(e2e_site_dashboard PROPERTIES LABELS e2e TIMEOUT 120 SKIP_RETURN_CODE 77
                       ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()
