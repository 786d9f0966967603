cmake_minimum_required(VERSION 3.20)
project(viscodem_consumer LANGUAGES CXX)
# io: the config reader (toml++), the image readers (stb) and the JSON reader (nlohmann-json)
# come with the component.
find_package(viscodem CONFIG REQUIRED COMPONENTS io)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE viscodem::viscodem viscodem::io)
