# ASan + UBSan for the whole build when NAVGW_SANITIZE is on (CI runs the unit tests this way).
if(NAVGW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
