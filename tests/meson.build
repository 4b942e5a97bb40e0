cmocka = dependency('cmocka')
subdir('core')
subdir('models')
