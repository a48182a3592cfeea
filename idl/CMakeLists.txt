# Protobuf schemas (configuration, reports) -> dtd3_proto.
# Generated into the build tree; never committed.
set(PROTO_SRCS)
set(PROTO_HDRS)
foreach(proto config report snapshot)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${proto}.proto)
  set(out_cc ${PROJECT_BINARY_DIR}/idl/${proto}.pb.cc)
  set(out_h ${PROJECT_BINARY_DIR}/idl/${proto}.pb.h)
  add_custom_command(
    OUTPUT ${out_cc} ${out_h}
    COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR} --cpp_out=${PROJECT_BINARY_DIR} ${src}
    DEPENDS ${src} protobuf::protoc
    COMMENT "protoc ${proto}.proto")
  list(APPEND PROTO_SRCS ${out_cc})
  list(APPEND PROTO_HDRS ${out_h})
endforeach()
add_library(dtd3_proto STATIC ${PROTO_SRCS} ${PROTO_HDRS})
target_include_directories(dtd3_proto SYSTEM PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(dtd3_proto PUBLIC protobuf::libprotobuf)

# DDS topic types: fastddsgen -> dtd3_wire (build tree only).
set(WIRE_OUT ${PROJECT_BINARY_DIR}/idl/dds)
set(WIRE_SRCS ${WIRE_OUT}/wire.cxx ${WIRE_OUT}/wirePubSubTypes.cxx)
add_custom_command(
  OUTPUT ${WIRE_SRCS} ${WIRE_OUT}/wire.h ${WIRE_OUT}/wirePubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${WIRE_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${WIRE_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/wire.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wire.idl
  COMMENT "fastddsgen wire.idl")
add_library(dtd3_wire STATIC ${WIRE_SRCS})
target_include_directories(dtd3_wire SYSTEM PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(dtd3_wire PUBLIC fastrtps fastcdr)
