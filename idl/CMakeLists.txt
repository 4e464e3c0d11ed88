# Messages: Protobuf (coopnav.v1) compiled into coopnav::msgs for services/.
# Libraries (gnss, estimator, vision, sim) never link this.
set(proto_root ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(GLOB_RECURSE COOPNAV_PROTOS CONFIGURE_DEPENDS ${proto_root}/*.proto)
set(generated)
foreach(proto ${COOPNAV_PROTOS})
  file(RELATIVE_PATH rel ${proto_root} ${proto})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  list(APPEND generated ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h)
endforeach()
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND protobuf::protoc -I ${proto_root} --cpp_out=${gen_dir} ${COOPNAV_PROTOS}
  DEPENDS ${COOPNAV_PROTOS} protobuf::protoc
  COMMENT "protoc: coopnav.v1 messages"
  VERBATIM)
add_library(coopnav_msgs SHARED ${generated})
add_library(coopnav::msgs ALIAS coopnav_msgs)
target_include_directories(coopnav_msgs SYSTEM PUBLIC ${gen_dir})
target_link_libraries(coopnav_msgs PUBLIC protobuf::libprotobuf)
