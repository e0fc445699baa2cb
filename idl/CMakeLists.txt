# Every message of the stack, generated from the IDL at build time:
# - ascento_data: plain C++ structs, typed constant groups, field visitors and typed topic handles
#   (ascento/data/*.hpp, ascento/topics.hpp), made by ascento_msggen from idl/*.idl and
#   config/topics.yaml; no DDS, so cores link it.
# - ascento_msgs: the fastddsgen types (ascento/msg/*.h) and the conversions between them and the
#   plain structs (ascento/msg/convert.hpp), for nodes and tools.
# fastddsgen also generates each file's includes, so one command generates all files at once
# (ENVIRONMENT-NOTES: give each output to one custom command only).

# The OMG IDL subset parser: the generator's front end, and what tools decode recordings with.
ascento_core_library(NAME ascento_idl_parser SOURCES parser/src/parser.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/parser/include)

add_executable(ascento_msggen gen/msggen.cpp)
target_link_libraries(ascento_msggen PRIVATE ascento_idl_parser yaml-cpp)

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

# The plain layer and the conversions, from the same IDL and the topic manifest.
set(data_root ${CMAKE_CURRENT_BINARY_DIR}/data_gen)
set(data_outputs ${data_root}/ascento/data/all.hpp ${data_root}/ascento/data/names.cpp
                 ${data_root}/ascento/topics.hpp)
foreach(idl ${ASCENTO_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  list(APPEND data_outputs ${data_root}/ascento/data/${stem}.hpp)
endforeach()
set(convert_outputs ${gen_dir}/convert.hpp ${gen_dir}/convert.cpp)
add_custom_command(
  OUTPUT ${data_outputs} ${convert_outputs}
  COMMAND ascento_msggen --manifest ${ASCENTO_CONFIG_DIR}/topics.yaml --data-out ${data_root}
          --wire-out ${gen_root} ${ASCENTO_IDL_FILES}
  DEPENDS ascento_msggen ${ASCENTO_IDL_FILES} ${ASCENTO_CONFIG_DIR}/topics.yaml
  COMMENT "Generating the plain message layer and topic handles"
  VERBATIM)

add_library(ascento_data STATIC ${data_root}/ascento/data/names.cpp)
target_include_directories(ascento_data PUBLIC ${data_root} ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_property(GLOBAL APPEND PROPERTY ASCENTO_CORE_TARGETS ascento_data)

add_library(ascento_msgs STATIC ${gen_sources} ${gen_dir}/idl_info.cpp ${gen_dir}/convert.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/idl_info_flatten.cpp)
target_include_directories(ascento_msgs PUBLIC ${gen_root} ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ascento_msgs PUBLIC ascento_data fastrtps fastcdr)
# Generated code is not ours to warn about.
set_source_files_properties(${gen_sources} PROPERTIES COMPILE_OPTIONS "-w")

ascento_add_test(NAME message_layer_test
  SOURCES test/message_layer_test.cpp
  LIBS ascento_msgs ascento_idl_cdr
  LABELS framework TIMEOUT 60)
if(TARGET message_layer_test)
  target_compile_definitions(message_layer_test PRIVATE
                             ASCENTO_MSGGEN="$<TARGET_FILE:ascento_msggen>")
  add_dependencies(message_layer_test ascento_msggen)
endif()
