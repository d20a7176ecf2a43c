# One place that applies the C++ standard, warnings and the optional sanitizers to every target.
function(evorec_target target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  get_target_property(_type ${target} TYPE)
  # Libraries are position-independent so that the Python module (a shared object) can link
  # them; no semantic interposition keeps GCC inlining their global functions as in an executable.
  if(_type STREQUAL "STATIC_LIBRARY" OR _type STREQUAL "OBJECT_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-semantic-interposition>)
  endif()
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wno-unused-parameter>)
  if(EVOREC_SANITIZE)
    target_compile_options(${target} PRIVATE
      $<$<COMPILE_LANGUAGE:CXX>:-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined>)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    # Under ASan Eigen would use its own aligned allocator, while Debian's prebuilt PCL frees
    # Eigen-owned memory with plain free(): ASan reports a bad free. glibc's malloc is aligned.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endfunction()
