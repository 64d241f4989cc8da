# The sensing chain (issue 3): deposition twin, scanCONTROL 2950-50 emulator, hand-eye assembler
# and calibration. Core code is in laam_core (src/core glob), nodelets in laam_nodelets
# (src/nodelets glob); this fragment adds the calibration tool, the benchmark and the tests.
# See docs/sensing_chain.md.

find_package(yaml-cpp REQUIRED)

add_executable(calibrate_hand_eye src/tools/calibrate_hand_eye.cpp)
target_link_libraries(calibrate_hand_eye laam_core yaml-cpp Boost::program_options)
install(TARGETS calibrate_hand_eye RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(benchmark_FOUND)
  add_executable(bench_scanner bench/bench_scanner.cpp)
  target_link_libraries(bench_scanner laam_core benchmark::benchmark)
endif()

if(CATKIN_ENABLE_TESTING)
  laam_add_core_gtest(test_deposition_twin test/test_deposition_twin.cpp)
  laam_add_core_gtest(test_twin_follower test/test_twin_follower.cpp)
  laam_add_core_gtest(test_rapid_twin test/test_rapid_twin.cpp)
  # RapidMotion's defaults against config/bridge.yaml and cell.launch, read as the tool reads them.
  laam_add_core_gtest(test_rapid_motion_config test/test_rapid_motion_config.cpp)
  target_include_directories(test_rapid_motion_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/tools ${YAML_CPP_INCLUDE_DIR})
  target_link_libraries(test_rapid_motion_config ${YAML_CPP_LIBRARIES})
  target_compile_definitions(test_rapid_motion_config PRIVATE LAAM_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config"
                             LAAM_LAUNCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}/launch")

  laam_add_core_gtest(test_scanner_model test/test_scanner_model.cpp)

  laam_add_core_gtest(test_hand_eye test/test_hand_eye.cpp)
  target_compile_definitions(test_hand_eye PRIVATE
    LAAM_CALIBRATE_HAND_EYE_EXE="${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/calibrate_hand_eye")
  add_dependencies(test_hand_eye calibrate_hand_eye)
endif()

# rostest: twin + emulator + assembler in one in-process nodelet manager, scripted robot.
if(CATKIN_ENABLE_TESTING AND TARGET laam_nodelets)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_sensing_chain test/sensing_chain.test test/test_sensing_chain.cpp)
  target_include_directories(test_sensing_chain PRIVATE ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
  target_link_libraries(test_sensing_chain laam_core ${catkin_LIBRARIES})
  add_dependencies(test_sensing_chain laam_nodelets ${PROJECT_NAME}_generate_messages_cpp)
endif()
