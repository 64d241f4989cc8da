# The full cell: CellSupervisor (globbed into laam_nodelets), its ROS-free helpers (build record,
# nominal surface; globbed into laam_core), the command-line client, cell.launch and the
# closed-loop rostests.
catkin_install_python(PROGRAMS scripts/laam_build
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  laam_add_core_gtest(test_build_record test/test_build_record.cpp)
endif()

if(CATKIN_ENABLE_TESTING AND TARGET laam_nodelets AND TARGET abb_controller_emulator)
  # The whole closed loop on the simulated cell (cell.launch). Needs robot_state_publisher.
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_cell_closed_loop test/cell_closed_loop.test test/test_cell_closed_loop.cpp)
  target_include_directories(test_cell_closed_loop PRIVATE ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
  target_link_libraries(test_cell_closed_loop ${catkin_LIBRARIES})
  add_dependencies(test_cell_closed_loop laam_nodelets abb_controller_emulator ${PROJECT_NAME}_generate_messages_cpp)
endif()
