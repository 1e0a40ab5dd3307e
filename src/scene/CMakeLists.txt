dragdem_layer(scene SOURCES scene.cpp insert.cpp tile.cpp DEPS dragdem_engine dragdem_body dragdem_io dragdem_core nlohmann_json::nlohmann_json)
