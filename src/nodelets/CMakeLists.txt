# laam_ros_support: ROS-side helpers shared by the nodelets (src/ros_support/: message
# conversions, plan markers, the supervisor's ROS clients). Static + PIC, linked into the
# nodelets and into the gtests that round-trip the conversions without a master.
add_library(laam_ros_support STATIC
  ../ros_support/msg_conversions.cpp
  ../ros_support/plan_markers.cpp
  ../ros_support/cell_clients.cpp)
set_target_properties(laam_ros_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
# ${CATKIN_DEVEL_PREFIX}/include: generated message and dynamic_reconfigure headers.
target_include_directories(laam_ros_support PUBLIC
  ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
target_compile_options(laam_ros_support PRIVATE ${LAAM_WARNINGS})
target_link_libraries(laam_ros_support PUBLIC laam_core ${catkin_LIBRARIES})
add_dependencies(laam_ros_support ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg
  ${catkin_EXPORTED_TARGETS})

# laam_nodelets: one nodelet per file (nodelet_plugins.xml), each translating messages and
# parameters for one class of the core.
add_library(laam_nodelets
  scanner_emulator_nodelet.cpp
  hand_eye_assembler_nodelet.cpp
  process_twin_nodelet.cpp
  rapid_bridge_nodelet.cpp
  correction_planner_nodelet.cpp
  cell_supervisor_nodelet.cpp)
# ${CATKIN_DEVEL_PREFIX}/include: generated message and dynamic_reconfigure headers.
target_include_directories(laam_nodelets PRIVATE
  ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
target_compile_options(laam_nodelets PRIVATE ${LAAM_WARNINGS})
target_link_libraries(laam_nodelets laam_ros_support laam_core laam_abb ${catkin_LIBRARIES})
add_dependencies(laam_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg
  ${catkin_EXPORTED_TARGETS})
install(TARGETS laam_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
