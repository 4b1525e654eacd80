mav_subdirectories(catalog)
