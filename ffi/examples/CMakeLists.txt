# The FXT C ABI from CMake: the Case 1 example and the C tests.
#
#   cmake -S ffi/examples -B build && cmake --build build && ./build/case1
#
# The build runs `cargo build --release -p fxt-ffi` in the repository (FXT_CARGO_BUILD=ON,
# the default), then links target/release/libfxt_ffi.a (CARGO_TARGET_DIR is honoured).
# In your own project, copy the block between the two "fxt_ffi" markers and point FXT_ROOT
# at the FXT checkout (or set FXT_FFI_LIBRARY and FXT_FFI_INCLUDE_DIR to an installed copy).
cmake_minimum_required(VERSION 3.13)
project(fxt_ffi_examples C)

# --- fxt_ffi: begin ---
set(FXT_ROOT "${CMAKE_CURRENT_LIST_DIR}/../.." CACHE PATH "FXT repository root")
option(FXT_CARGO_BUILD "Build libfxt_ffi.a with cargo as part of this build" ON)
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(FXT_CARGO_TARGET_DIR "$ENV{CARGO_TARGET_DIR}")
else()
  set(FXT_CARGO_TARGET_DIR "${FXT_ROOT}/target")
endif()
set(FXT_FFI_LIBRARY "${FXT_CARGO_TARGET_DIR}/release/${CMAKE_STATIC_LIBRARY_PREFIX}fxt_ffi${CMAKE_STATIC_LIBRARY_SUFFIX}"
    CACHE FILEPATH "libfxt_ffi.a")
set(FXT_FFI_INCLUDE_DIR "${FXT_ROOT}/ffi/include" CACHE PATH "directory of fxt_ffi.h")

add_library(fxt_ffi STATIC IMPORTED GLOBAL)
set_target_properties(fxt_ffi PROPERTIES
  IMPORTED_LOCATION "${FXT_FFI_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${FXT_FFI_INCLUDE_DIR}")
# A Rust static library needs the C runtime's threads, dl and math libraries.
find_package(Threads REQUIRED)
set_property(TARGET fxt_ffi PROPERTY INTERFACE_LINK_LIBRARIES Threads::Threads ${CMAKE_DL_LIBS} m)
# Keep only the functions used: the archive holds all of Rust's std (an executable using
# one model: about 0.4 MB stripped instead of 1.2 MB).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  set_property(TARGET fxt_ffi PROPERTY INTERFACE_LINK_OPTIONS "-Wl,--gc-sections")
endif()
if(FXT_CARGO_BUILD)
  find_program(CARGO cargo)
  if(NOT CARGO)
    message(FATAL_ERROR "cargo not found: install Rust, or set FXT_CARGO_BUILD=OFF and FXT_FFI_LIBRARY")
  endif()
  add_custom_target(fxt_ffi_cargo
    COMMAND "${CARGO}" build --release -p fxt-ffi
    WORKING_DIRECTORY "${FXT_ROOT}"
    BYPRODUCTS "${FXT_FFI_LIBRARY}"
    COMMENT "cargo build --release -p fxt-ffi"
    USES_TERMINAL)
  add_dependencies(fxt_ffi fxt_ffi_cargo)
endif()
# --- fxt_ffi: end ---

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  # -ffp-contract=off: no fused multiply-add, so case1 rounds like the Rust code.
  set(FXT_C_FLAGS -Wall -Wextra -Werror -pedantic -ffp-contract=off)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_executable(case1 case1.c)
target_include_directories(case1 PRIVATE "${CMAKE_CURRENT_LIST_DIR}")
target_compile_options(case1 PRIVATE ${FXT_C_FLAGS})
target_link_libraries(case1 PRIVATE fxt_ffi m)

add_executable(bad_input tests/bad_input.c)
target_include_directories(bad_input PRIVATE "${CMAKE_CURRENT_LIST_DIR}")
target_compile_options(bad_input PRIVATE ${FXT_C_FLAGS})
target_link_libraries(bad_input PRIVATE fxt_ffi m)

enable_testing()
add_test(NAME bad_input COMMAND bad_input)
