find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE REODESIC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(reodesic_tests ${REODESIC_TEST_SOURCES})
target_link_libraries(reodesic_tests PRIVATE reodesic_lib GTest::gtest GTest::gtest_main)
target_compile_options(reodesic_tests PRIVATE ${REODESIC_WARNINGS})
# Real data lives beside the project, never inside it.
get_filename_component(REODESIC_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
target_compile_definitions(reodesic_tests PRIVATE
  REODESIC_DATA_DIR="${REODESIC_DATA_DIR}"
  REODESIC_CLI="$<TARGET_FILE:reodesic>")
add_dependencies(reodesic_tests reodesic)
gtest_discover_tests(reodesic_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
# The HTML report rendered by headless Chromium (skipped without /usr/bin/chromium or the viewer);
# the screenshots stay in <build>/tests/viz/.
add_test(NAME viz.browser_report
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viz/browser_test.sh $<TARGET_FILE:reodesic>
          ${CMAKE_CURRENT_BINARY_DIR}/viz ${REODESIC_VIEWER_BUILT})
set_tests_properties(viz.browser_report PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
