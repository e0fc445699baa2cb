# Every message of the stack, generated from the IDL at build time into one library.
# fastddsgen also generates each file's includes, so one command generates all files at once
# (ENVIRONMENT-NOTES: give each output to one custom command only).

file(GLOB ASCENTO_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
list(SORT ASCENTO_IDL_FILES)
set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_dir ${gen_root}/ascento/msg)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(gen_sources "")
set(gen_headers "")
foreach(idl ${ASCENTO_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  list(APPEND gen_sources ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}PubSubTypes.cxx)
  list(APPEND gen_headers ${gen_dir}/${stem}.h ${gen_dir}/${stem}PubSubTypes.h)
endforeach()

# -cs: case-sensitive (else `Header header;` is a duplicate identifier).
# -typeros2: ROS 2 type names (ascento::msg::dds_::Imu_), so a ROS 2 machine can see the topics.
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -cs -typeros2 -replace -d ${gen_dir} ${ASCENTO_IDL_FILES} > ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen.log
  DEPENDS ${ASCENTO_IDL_FILES}
  COMMENT "Generating message code from ${CMAKE_CURRENT_SOURCE_DIR}/*.idl"
  VERBATIM)

# The IDL hash and text, embedded: heartbeats carry the hash, the recorder writes the text as
# MCAP schema data.
add_custom_command(
  OUTPUT ${gen_dir}/idl_info.hpp ${gen_dir}/idl_info.cpp ${gen_dir}/msg_traits.hpp
  COMMAND ${CMAKE_COMMAND} -DOUT_DIR=${gen_dir} "-DIDL_FILES=${ASCENTO_IDL_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${ASCENTO_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "Hashing and embedding the IDL"
  VERBATIM)

add_library(ascento_msgs STATIC ${gen_sources} ${gen_dir}/idl_info.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/idl_info_flatten.cpp)
target_include_directories(ascento_msgs PUBLIC ${gen_root} ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ascento_msgs PUBLIC fastrtps fastcdr)
# Generated code is not ours to warn about.
set_source_files_properties(${gen_sources} PROPERTIES COMPILE_OPTIONS "-w")
