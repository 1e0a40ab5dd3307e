# The report layer: the paper's tables, fits and ordering checks from a
# campaign database (dragdem analyze) and its figures (dragdem plot, which
# runs tools/plot/dragdem_plot.py with matplotlib).
dragdem_layer(report SOURCES report.cpp campaign_data.cpp tables.cpp
  DEPS dragdem_analysis dragdem_body dragdem_io dragdem_core SQLite::SQLite3 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(dragdem_report PRIVATE DRAGDEM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
