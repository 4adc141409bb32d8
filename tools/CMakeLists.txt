# The `envmap` command-line tool: one source file per subcommand (tools/envmap/cmd_*.cpp).
# Its shared layer (argument parsing, exit codes, option groups, JSON output) is the library
# envmap_cli_common, which envmap-bench (bench/accuracy/) links as well. It compiles against
# the library's headers only: `envmap` links the shipped library, envmap-bench the internal
# one (libenvmap/CMakeLists.txt), so a shared build never links both.
find_package(nlohmann_json 3 CONFIG REQUIRED)
add_library(envmap_cli_common STATIC envmap/cli.cpp envmap/options.cpp)
target_include_directories(envmap_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/envmap)
target_link_libraries(envmap_cli_common PUBLIC nlohmann_json::nlohmann_json glm::glm PRIVATE envmap_warnings)
target_include_directories(envmap_cli_common PUBLIC $<TARGET_PROPERTY:envmap,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(envmap_cli_common PUBLIC $<TARGET_PROPERTY:envmap,INTERFACE_COMPILE_DEFINITIONS>)

file(GLOB ENVMAP_CLI_SOURCES CONFIGURE_DEPENDS envmap/cmd_*.cpp)
add_executable(envmap_cli envmap/main.cpp ${ENVMAP_CLI_SOURCES})
set_target_properties(envmap_cli PROPERTIES OUTPUT_NAME envmap)
target_link_libraries(envmap_cli PRIVATE envmap_cli_common envmap envmap_warnings)
