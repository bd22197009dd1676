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
