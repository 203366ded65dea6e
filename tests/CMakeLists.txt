find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per tier of the test pyramid; every .cpp of a tier is a file of laws or cases.
foreach(tier unit scenario regression)
  file(GLOB TIER_SOURCES CONFIGURE_DEPENDS ${tier}/*.cpp)
  if(TIER_SOURCES)
    add_executable(cgdem_${tier}_tests ${TIER_SOURCES})
    target_include_directories(cgdem_${tier}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(cgdem_${tier}_tests PRIVATE ${CGDEM_WARNINGS})
    target_compile_definitions(cgdem_${tier}_tests PRIVATE
      CGDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CGDEM_BINARY="$<TARGET_FILE:cgdem>")
    target_link_libraries(cgdem_${tier}_tests PRIVATE cgdem_core GTest::gtest_main)
    add_dependencies(cgdem_${tier}_tests cgdem)
    gtest_discover_tests(cgdem_${tier}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${tier})
  endif()
endforeach()

# The Python tier: the tables, the package and the tutorial under Debian's
# /usr/bin/python3 with python3-pytest (scripts/install-deps installs it).
find_program(CGDEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(CGDEM_PYTHON3)
  add_test(NAME python COMMAND ${CGDEM_PYTHON3} -m pytest -q -p no:cacheprovider
                               ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES LABELS python
                       ENVIRONMENT "CGDEM_BINARY=$<TARGET_FILE:cgdem>;PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
endif()
