# A project outside navgw that uses its installed libraries (the test install.consumer builds it against a
# scratch installation): find_package(navgw CONFIG) and the imported targets.
cmake_minimum_required(VERSION 3.25)
project(navgw_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(navgw 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE navgw::can_protocol navgw::nav navgw::fusion)
