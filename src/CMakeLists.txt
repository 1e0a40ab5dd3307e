# One folder per layer; data flows downwards in this list. Each folder defines
# a library dragdem_<layer> with dragdem_layer(<layer> SOURCES... DEPS ...).
function(dragdem_layer layer)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  add_library(dragdem_${layer} STATIC ${L_SOURCES})
  target_include_directories(dragdem_${layer} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(dragdem_${layer} PUBLIC ${L_DEPS} PRIVATE dragdem_options)
endfunction()

set(DRAGDEM_LAYERS core contact neighbor integrate body engine config io analysis scene observe run campaign report render)
add_library(dragdem INTERFACE)
foreach(layer IN LISTS DRAGDEM_LAYERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
  if(TARGET dragdem_${layer})
    target_link_libraries(dragdem INTERFACE dragdem_${layer})
  endif()
endforeach()
