# Tests of the report layer: analyze and plot on a synthetic campaign database.
dragdem_test(test_report SOURCES test_report.cpp LIBS dragdem_report dragdem_body SQLite::SQLite3)
add_dependencies(test_report dragdem_cli)
# dragdem reproduce (REPRODUCTION.md) on a synthetic campaign; the paper's tables checked against its tex.
dragdem_test(test_reproduce SOURCES test_reproduce.cpp LIBS dragdem_report SQLite::SQLite3)
target_compile_definitions(test_reproduce PRIVATE
  DRAGDEM_PAPER_TEX="${PROJECT_SOURCE_DIR}/../shared/paper/intruder-shape-paper.tex")
add_dependencies(test_reproduce dragdem_cli)
# Each claim's encoding (src/report/claims/) on synthetic tables with a known verdict.
dragdem_test(test_claims SOURCES test_claims.cpp LIBS dragdem_report dragdem_body)
