# A consumer of an installed libenvmap (scripts/test-install):
#   cmake -S tests/consumer -B b -DCMAKE_PREFIX_PATH=P && cmake --build b && b/envmap_consumer
cmake_minimum_required(VERSION 3.21)
project(envmap_consumer LANGUAGES CXX)
find_package(envmap 0.1 REQUIRED)
add_executable(envmap_consumer consumer.cpp)
target_compile_features(envmap_consumer PRIVATE cxx_std_20)
target_link_libraries(envmap_consumer PRIVATE envmap::envmap)
