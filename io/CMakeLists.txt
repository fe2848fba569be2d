# The project's inputs and outputs, below every stage: the strict YAML reader, its number
# syntax and its one error format; JSON (nlohmann); the command lines' parser (CLI11). The
# generator, the runtime, the simulator and the tuner may all link it; it links none of them.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(ars_io STATIC error.cpp file.cpp yaml.cpp json.cpp cli.cpp)
add_library(ars::io ALIAS ars_io)
target_include_directories(ars_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ars_io PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp fmt::fmt
                      PRIVATE ars::warnings)
target_compile_features(ars_io PUBLIC cxx_std_20)
