# The report layer: the paper's tables, fits and ordering checks from a
# campaign database (dragdem analyze) and its figures (dragdem plot, which
# runs tools/plot/dragdem_plot.py with matplotlib), and REPRODUCTION.md, the
# paper's numbers (paper_reference.cpp) beside ours (dragdem reproduce). The
# paper's claims, one unit each, live in claims/ (claims/claim.hpp). dragdem
# fields reads a run's coarse-grained fields back and measures its void.
dragdem_layer(report SOURCES report.cpp campaign_data.cpp tables.cpp paper_reference.cpp reproduce.cpp
  claims/relation.cpp claims/verdict.cpp claims/kit.cpp claims/registry.cpp claims/claims_report.cpp
  claims/drag.cpp claims/contacts.cpp claims/lift.cpp claims/depth.cpp claims/profile.cpp
  python_tool.cpp fields_maps.cpp
  DEPS dragdem_run dragdem_observe dragdem_analysis dragdem_body dragdem_config dragdem_io dragdem_core SQLite::SQLite3 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(dragdem_report PRIVATE DRAGDEM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
# The commit REPRODUCTION.md names: `git describe` at build time, into a generated header.
set(DRAGDEM_GIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/report/git_describe.hpp)
add_custom_target(dragdem_git_describe
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${DRAGDEM_GIT_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/git_describe.cmake
  BYPRODUCTS ${DRAGDEM_GIT_HEADER}
  COMMENT "git describe for dragdem reproduce")
add_dependencies(dragdem_report dragdem_git_describe)
target_include_directories(dragdem_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
