# laam_egm_proto: ABB's EGM messages (egm.proto) compiled with protoc.
# Consumers: target_link_libraries(x laam_egm_proto) and #include <egm.pb.h> (namespace abb::egm).
# Static and PIC: linked into liblaam_nodelets.so and test executables exactly once, so the
# protobuf descriptors are registered only once per process.
set(LAAM_EGM_PROTO_DIR ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(
  OUTPUT ${LAAM_EGM_PROTO_DIR}/egm.pb.cc ${LAAM_EGM_PROTO_DIR}/egm.pb.h
  COMMAND ${Protobuf_PROTOC_EXECUTABLE}
          --cpp_out=${LAAM_EGM_PROTO_DIR} -I${CMAKE_CURRENT_SOURCE_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/egm.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/egm.proto
  COMMENT "protoc proto/egm.proto"
  VERBATIM)
add_library(laam_egm_proto STATIC ${LAAM_EGM_PROTO_DIR}/egm.pb.cc)
set_target_properties(laam_egm_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(laam_egm_proto SYSTEM PUBLIC ${LAAM_EGM_PROTO_DIR} ${Protobuf_INCLUDE_DIRS})
target_link_libraries(laam_egm_proto PUBLIC ${Protobuf_LIBRARIES})
