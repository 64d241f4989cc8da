# The full cell: CellSupervisor (globbed into laam_nodelets), its ROS-free helpers (build record,
# nominal surface; globbed into laam_core), the command-line client, cell.launch and the
# closed-loop rostests.
catkin_install_python(PROGRAMS scripts/laam_build
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  laam_add_core_gtest(test_build_record test/test_build_record.cpp)
endif()
