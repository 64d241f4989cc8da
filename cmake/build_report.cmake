# Build reports (issue 5, section 5): the comparison table beside the paper's values and the
# figures (measured surface per cycle, XZ profiles per cycle) from the CellSupervisor's build
# folders. The core (src/core/build_figures.cpp) is in laam_core via the src/core glob; this
# fragment adds the command-line tool and its tests. See docs/file_formats.md ("Build folder").

add_executable(laam_report src/tools/laam_report.cpp)
target_link_libraries(laam_report laam_core Boost::program_options)
install(TARGETS laam_report RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  laam_add_core_gtest(test_build_figures test/test_build_figures.cpp)
  target_compile_definitions(test_build_figures PRIVATE
    LAAM_REPORT_EXE="${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/laam_report")
  add_dependencies(test_build_figures laam_report)
endif()
