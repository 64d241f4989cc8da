# ABB bridge (issue 4, section 2): the ROS-free RWS 1.0 / EGM client library laam_abb, the
# RapidBridge nodelet's link to it, and the bridge's tests. See docs/rapid_bridge.md.
# Debian: libcurl4-openssl-dev, libprotobuf-dev + protobuf-compiler (via laam_egm_proto from
# cmake/abb_10_emulator.cmake), libcpp-httplib-dev + libssl-dev (tests only).
find_package(CURL REQUIRED)
find_package(Threads REQUIRED)

if(NOT TARGET laam_egm_proto)
  message(FATAL_ERROR "abb_20_bridge.cmake needs the laam_egm_proto target (cmake/abb_10_emulator.cmake)")
endif()
set(LAAM_ABB_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/abb/rws_client.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/abb/egm_receiver.cpp)
# STATIC + PIC: linked into liblaam_nodelets.so and test executables exactly once, so the
# protobuf descriptors of laam_egm_proto (also static) are registered only once per process.
add_library(laam_abb STATIC ${LAAM_ABB_SOURCES})
set_target_properties(laam_abb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(laam_abb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(laam_abb PRIVATE -Wall -Wextra)
target_link_libraries(laam_abb PUBLIC CURL::libcurl nlohmann_json::nlohmann_json Threads::Threads
  laam_egm_proto)
if(TARGET laam_nodelets)
  # The RapidBridge nodelet (src/nodelets/rapid_bridge_nodelet.cpp) uses laam_abb.
  target_link_libraries(laam_nodelets laam_abb)
endif()

if(CATKIN_ENABLE_TESTING)
  # The fake RWS server of the tests: Debian's cpp-httplib is a compiled library; its .pc file
  # carries the feature defines the header must see (ABI). OpenSSL: MD5 for the digest check.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(OpenSSL REQUIRED)
  catkin_add_gtest(test_rws_client test/test_rws_client.cpp test/gtest_main.cpp)
  target_link_libraries(test_rws_client laam_abb PkgConfig::CPP_HTTPLIB OpenSSL::Crypto Threads::Threads)
endif()

if(CATKIN_ENABLE_TESTING)
  laam_add_core_gtest(test_program_validator test/test_program_validator.cpp)
  catkin_add_gtest(test_egm_receiver test/test_egm_receiver.cpp test/gtest_main.cpp)
  target_link_libraries(test_egm_receiver laam_abb)
endif()

if(CATKIN_ENABLE_TESTING AND TARGET laam_nodelets)
  # The scripted fake IRC5 (RWS 1.0 + EGM) as a process, and the bridge's rostest against it.
  add_executable(fake_abb_controller test/fake_abb_controller_main.cpp)
  target_link_libraries(fake_abb_controller laam_egm_proto PkgConfig::CPP_HTTPLIB OpenSSL::Crypto
    Threads::Threads)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_rapid_bridge test/rapid_bridge.test test/test_rapid_bridge.cpp)
  target_include_directories(test_rapid_bridge PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_rapid_bridge laam_abb ${catkin_LIBRARIES})
  add_dependencies(test_rapid_bridge laam_nodelets fake_abb_controller
    ${PROJECT_NAME}_generate_messages_cpp)
endif()

if(CATKIN_ENABLE_TESTING AND TARGET laam_nodelets AND TARGET laam_abb_emulator)
  # The bridge against the controller emulator (ControllerEmulator inside the test process).
  add_rostest_gtest(test_rapid_bridge_emulator test/rapid_bridge_emulator.test
    test/test_rapid_bridge_emulator.cpp)
  target_include_directories(test_rapid_bridge_emulator PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_rapid_bridge_emulator laam_abb_emulator laam_abb ${catkin_LIBRARIES})
  add_dependencies(test_rapid_bridge_emulator laam_nodelets ${PROJECT_NAME}_generate_messages_cpp)
endif()

if(CATKIN_ENABLE_TESTING AND TARGET laam_nodelets AND TARGET abb_controller_emulator)
  # The chain RAPID -> emulator process -> /joint_states -> robot_state_publisher -> tf, with the
  # cell's tool and work object (config/bridge.yaml). Needs robot_state_publisher at run time.
  add_rostest_gtest(test_bridge_chain test/bridge_chain.test test/test_bridge_chain.cpp)
  target_include_directories(test_bridge_chain PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_bridge_chain laam_abb ${catkin_LIBRARIES})
  add_dependencies(test_bridge_chain laam_nodelets abb_controller_emulator
    ${PROJECT_NAME}_generate_messages_cpp)
endif()
