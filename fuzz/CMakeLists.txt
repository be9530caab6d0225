# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets for the pure codecs (ROOMSCAN_FUZZ=ON, clang only). The codec sources are compiled in
# directly, so the fuzzers need neither PCL nor the io library. Run: scripts/run-fuzzers.sh BUILD_DIR SECONDS
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROOMSCAN_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
foreach(codec lms2xx tilt_can)
  add_executable(fuzz_${codec} fuzz_${codec}.cpp ${PROJECT_SOURCE_DIR}/io/src/${codec}_codec.cpp)
  target_include_directories(fuzz_${codec} PRIVATE ${PROJECT_SOURCE_DIR}/io/include)
  target_compile_features(fuzz_${codec} PRIVATE cxx_std_17)
  target_compile_options(fuzz_${codec} PRIVATE -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
                                                -fno-sanitize-recover=all)
  target_link_options(fuzz_${codec} PRIVATE -fsanitize=fuzzer,address,undefined)
  # roomscan_set_warnings() uses GCC's -Wshadow=local, which clang does not know.
  target_compile_options(fuzz_${codec} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(ROOMSCAN_WERROR)
    target_compile_options(fuzz_${codec} PRIVATE -Werror)
  endif()
endforeach()
