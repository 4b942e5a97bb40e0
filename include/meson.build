install_headers('npgpe.h', 'npgpe_models.h')
