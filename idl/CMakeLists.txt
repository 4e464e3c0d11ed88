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
coopnav_install_library(coopnav_msgs)

# The DDS envelope, generated for each vendor into its own folder (both tools emit
# coopnav.h). Debian's CycloneDDS package has no idlc target: call the tool directly.
find_program(COOPNAV_IDLC idlc REQUIRED)
find_program(COOPNAV_FASTDDSGEN fastddsgen REQUIRED)
set(envelope_idl ${CMAKE_CURRENT_SOURCE_DIR}/coopnav.idl)
set(cyclone_gen ${CMAKE_CURRENT_BINARY_DIR}/gen_cyclone)
set(fastdds_gen ${CMAKE_CURRENT_BINARY_DIR}/gen_fastdds)
add_custom_command(
  OUTPUT ${cyclone_gen}/coopnav.c ${cyclone_gen}/coopnav.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_gen}
  COMMAND ${COOPNAV_IDLC} -l c -o ${cyclone_gen} ${envelope_idl}
  DEPENDS ${envelope_idl}
  COMMENT "idlc: coopnav::Envelope for Cyclone DDS"
  VERBATIM)
add_custom_command(
  OUTPUT ${fastdds_gen}/coopnav.cxx ${fastdds_gen}/coopnav.h
         ${fastdds_gen}/coopnavPubSubTypes.cxx ${fastdds_gen}/coopnavPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_gen}
  COMMAND ${COOPNAV_FASTDDSGEN} -replace -d ${fastdds_gen} ${envelope_idl}
  DEPENDS ${envelope_idl}
  COMMENT "fastddsgen: coopnav::Envelope for Fast DDS"
  VERBATIM)
add_library(coopnav_envelope_cyclone STATIC ${cyclone_gen}/coopnav.c)
target_include_directories(coopnav_envelope_cyclone SYSTEM PUBLIC ${cyclone_gen})
target_link_libraries(coopnav_envelope_cyclone PUBLIC CycloneDDS::ddsc)
add_library(coopnav_envelope_fastdds STATIC ${fastdds_gen}/coopnav.cxx ${fastdds_gen}/coopnavPubSubTypes.cxx)
target_include_directories(coopnav_envelope_fastdds SYSTEM PUBLIC ${fastdds_gen})
target_link_libraries(coopnav_envelope_fastdds PUBLIC fastrtps fastcdr)
