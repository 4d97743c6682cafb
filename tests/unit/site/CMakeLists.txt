# The site dashboard's cell book and flag parsers (aura_site), no broker needed.
if(TARGET aura_site)
  aura_add_test(test_cell_book SOURCES test_cell_book.cpp LIBRARIES aura_site)
endif()
