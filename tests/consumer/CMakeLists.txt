# A small project that uses cablestiff the way a user would: from the installed package
# (find_package) or from a source tree (add_subdirectory, CABLESTIFF_SOURCE_DIR set).
cmake_minimum_required(VERSION 3.21)
project(cablestiff_consumer LANGUAGES CXX)

if(CABLESTIFF_SOURCE_DIR)
  add_subdirectory(${CABLESTIFF_SOURCE_DIR} cablestiff)
else()
  find_package(cablestiff 0.1 REQUIRED COMPONENTS sundials)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cablestiff::sundials)
