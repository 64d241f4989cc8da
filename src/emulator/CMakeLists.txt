# laam_abb_emulator: the ROS-free stand-in for the IRC5 (RWS 1.0 server, strict RAPID
# interpreter, EGM); docs/controller_emulator.md. The executable is src/tools/abb_controller_emulator.cpp.
add_library(laam_abb_emulator STATIC controller_emulator.cpp)
target_compile_options(laam_abb_emulator PRIVATE ${LAAM_WARNINGS})
target_link_libraries(laam_abb_emulator PUBLIC laam_core laam_egm_proto PkgConfig::CPP_HTTPLIB
  OpenSSL::Crypto Threads::Threads nlohmann_json::nlohmann_json)
