foreach t : ['test_lqr', 'test_quadrotor']
  test(t, executable(t, t + '.c', dependencies : [npgpe_dep, cmocka, m_dep]),
    suite : 'models', timeout : 120)
endforeach
