cmake_minimum_required(VERSION 3.16)
project(laam_correction LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  # The geometry pipeline is 10-50x slower unoptimised (CGAL, PCL): default to an optimised build.
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(LAAM_CATKIN_COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs visualization_msgs
  tf2 tf2_ros tf2_eigen tf2_geometry_msgs pcl_conversions actionlib actionlib_msgs
  message_generation urdf kdl_parser)
find_package(catkin REQUIRED COMPONENTS ${LAAM_CATKIN_COMPONENTS})
find_package(Eigen3 REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common filters io kdtree search)
find_package(CGAL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(yaml-cpp REQUIRED)  # laam_experiment reads config/bridge.yaml without ROS

add_message_files(FILES ToolSegment.msg ToolPath.msg DefectReport.msg RobotState.msg HeightMap.msg)
add_service_files(FILES GetResolution.srv SetResolution.srv GetAvailableResolutions.srv PlanCorrection.srv)
add_action_files(FILES BuildPart.action ExecuteProgram.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs actionlib_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES laam_core
  CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs actionlib_msgs
  DEPENDS EIGEN3 PCL OpenCV
)

# ---------------------------------------------------------------------------
# laam_core: the ROS-free algorithm library (PCL, CGAL, Eigen, OpenCV only).
# Every src/core/*.cpp belongs to it; no ROS include path is given to it.
# ---------------------------------------------------------------------------
file(GLOB LAAM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(laam_core ${LAAM_CORE_SOURCES})
target_include_directories(laam_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIR} ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(laam_core PUBLIC ${PCL_DEFINITIONS})
target_compile_options(laam_core PRIVATE -Wall -Wextra)
target_link_libraries(laam_core PUBLIC
  ${PCL_LIBRARIES} CGAL::CGAL ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

# ---------------------------------------------------------------------------
# laam_nodelets: one nodelet per src/nodelets/*.cpp, thin wrappers over laam_core.
# ---------------------------------------------------------------------------
file(GLOB LAAM_NODELET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/nodelets/*.cpp)
if(LAAM_NODELET_SOURCES)
  add_library(laam_nodelets ${LAAM_NODELET_SOURCES})
  target_include_directories(laam_nodelets PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(laam_nodelets laam_core ${catkin_LIBRARIES})
  add_dependencies(laam_nodelets ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  install(TARGETS laam_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
endif()

# ---------------------------------------------------------------------------
# Command-line tools (run with rosrun or straight from the build tree).
# ---------------------------------------------------------------------------
add_executable(plan_correction src/tools/plan_correction.cpp)
target_link_libraries(plan_correction laam_core Boost::program_options)
add_executable(make_synthetic_scan src/tools/make_synthetic_scan.cpp)
target_link_libraries(make_synthetic_scan laam_core Boost::program_options)

# The paper's experiment on the deposition twin, through the same build-cycle code as the cell.
add_executable(laam_experiment src/tools/laam_experiment.cpp)
target_link_libraries(laam_experiment laam_core Boost::program_options ${YAML_CPP_LIBRARIES})
target_include_directories(laam_experiment PRIVATE ${YAML_CPP_INCLUDE_DIR})

install(TARGETS laam_core plan_correction make_synthetic_scan laam_experiment
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config examples launch urdf rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------
# Benchmarks (Google Benchmark); see docs/benchmarks.md.
# ---------------------------------------------------------------------------
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_pipeline bench/bench_pipeline.cpp)
  target_link_libraries(bench_pipeline laam_core benchmark::benchmark)
endif()

# ---------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  set(LAAM_TEST_DEFS
    LAAM_TEST_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/fixtures"
    LAAM_SHARED_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    LAAM_PLAN_CORRECTION_EXE="${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/plan_correction"
    LAAM_URDF_PATH="${CMAKE_CURRENT_SOURCE_DIR}/urdf/laam_cell.urdf")
  catkin_add_gtest(test_core
    test/gtest_main.cpp
    test/test_geometry_types.cpp
    test/test_cloud_filter.cpp
    test/test_reference_slice.cpp
    test/test_dbscan.cpp
    test/test_concave_hull.cpp
    test/test_deposition_region.cpp
    test/test_zigzag.cpp
    test/test_line_segmentation.cpp
    test/test_toolpath_assembly.cpp
    test/test_correction_planner.cpp
    test/test_build_cycle.cpp
    test/test_io.cpp
    test/test_rapid_writer.cpp
    test/test_build_runner.cpp
  )
  target_link_libraries(test_core laam_core)
  target_compile_definitions(test_core PRIVATE ${LAAM_TEST_DEFS})

  # A gtest of the core: our main, laam_core, the fixture/data paths. Fragments use it too.
  function(laam_add_core_gtest name)
    catkin_add_gtest(${name} ${ARGN} test/gtest_main.cpp)
    target_link_libraries(${name} laam_core)
    target_compile_definitions(${name} PRIVATE ${LAAM_TEST_DEFS})
  endfunction()

  laam_add_core_gtest(test_real_scan test/test_real_scan.cpp)
  laam_add_core_gtest(test_plan_correction_cli test/test_plan_correction_cli.cpp)
  add_dependencies(test_plan_correction_cli plan_correction)

  # URDF kinematics against ABB's published wrist-centre positions (KDL, no ROS master).
  catkin_add_gtest(test_urdf_kinematics test/test_urdf_kinematics.cpp)
  target_include_directories(test_urdf_kinematics PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_urdf_kinematics ${catkin_LIBRARIES})
  target_compile_definitions(test_urdf_kinematics PRIVATE ${LAAM_TEST_DEFS})
endif()

# ---------------------------------------------------------------------------
# Per-feature additions (nodes, tools, rostests): cmake/*.cmake, included in name order.
# ---------------------------------------------------------------------------
file(GLOB LAAM_CMAKE_FRAGMENTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake)
list(SORT LAAM_CMAKE_FRAGMENTS)
foreach(fragment ${LAAM_CMAKE_FRAGMENTS})
  include(${fragment})
endforeach()
