# Built on every platform; tests/cross/run.sh compares its output between the
# build machine and a cross-built target under qemu-user.
checkpoint_portability = executable('checkpoint_portability', 'checkpoint_portability.c',
  dependencies : npgpe_dep)
