# The `envmap` command-line tool: one source file per subcommand (tools/envmap/cmd_*.cpp).
file(GLOB ENVMAP_CLI_SOURCES CONFIGURE_DEPENDS envmap/*.cpp)
add_executable(envmap_cli ${ENVMAP_CLI_SOURCES})
set_target_properties(envmap_cli PROPERTIES OUTPUT_NAME envmap)
target_link_libraries(envmap_cli PRIVATE envmap envmap_warnings)
target_compile_definitions(envmap_cli PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(nlohmann_json 3 CONFIG REQUIRED)
target_link_libraries(envmap_cli PRIVATE nlohmann_json::nlohmann_json)
