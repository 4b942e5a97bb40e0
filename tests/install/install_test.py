#!/usr/bin/env python3
"""`meson install` into a temporary prefix, then build user programs out of
tree against it, in C (pkg-config: shared, static, fully static), CMake,
Fortran and Python, and run them.

  install_test.py --meson MESON... --source SRC --cc CC... --cxx CXX...
                  [--fc FC...] PROGRAM.c [PROGRAM.c ...]

The source tree is configured afresh in a temporary directory with
--prefix inside it, so the real prefix is what the .pc file says, and
neither the source tree nor the calling build tree is written to. It is
configured as a packager would build the library alone: -Dtests=disabled
-Dexamples=disabled, with pkg-config seeing only eigen3 and gsl (cmocka
hidden), which proves that the library builds without cmocka. pkg-config
then sees only the installed npgpe.pc (PKG_CONFIG_LIBDIR), which proves that
the .pc file needs no other .pc file (no Requires on eigen3 or gsl).

Phases, each a failure if it does not work:
 0. configure, build and install without cmocka;
 1. installed files: every public header of include/, libnpgpe.so (with its
    SONAME link), libnpgpe.a, npgpe.pc without Requires, the CMake package,
    the man pages when doxygen is installed;
 2. the installed headers compile alone as C99 and as C++ (-pedantic -Werror);
 3. shared: cc prog.c $(pkg-config --cflags --libs npgpe), needs
    libnpgpe.so.N, runs with the installed library;
    CMake: find_package(npgpe) in tests/install/cmake, npgpe::npgpe and
    npgpe::npgpe_static (skipped without cmake);
    Fortran: bindings/fortran/tests/test_quadratic.f90 compiled against the
    installed npgpe.mod with npgpe.pc's fflags and flibs (skipped without
    --fc);
    Python: consumer.py with the installed package, no environment variable
    naming the library;
    man: `man npgpe`, `man npgpe_models`, `man npgpe_step` from the prefix;
 4. static: first with -Wl,-Bstatic -lnpgpe -Wl,-Bdynamic substituted into
    pkg-config --static --libs (the shared library still installed), then
    with the shared library removed from the prefix, so that only libnpgpe.a
    is visible: cc prog.c $(pkg-config --static --cflags --libs npgpe); each
    program needs no libnpgpe.so and runs;
 5. fully static (cc -static ...), which checks that Libs.private names
    everything the archive needs; skipped only when the toolchain has no
    static libc/libstdc++/GSL at all.
Set NPGPE_KEEP_INSTALL_TMP=1 to keep the temporary directory.
"""

import glob
import os
import shlex
import shutil
import subprocess
import sys
import tempfile


def parse_args(argv):
    opts = {'meson': [], 'source': [], 'cc': [], 'cxx': [], 'fc': [], 'programs': []}
    key = 'programs'
    for a in argv:
        if a.startswith('--') and a[2:] in opts:
            key = a[2:]
        else:
            opts[key].append(a)
            if key == 'source':
                key = 'programs'
    if not (opts['meson'] and opts['source'] and opts['cc'] and opts['cxx'] and opts['programs']):
        sys.exit(__doc__)
    opts['source'] = opts['source'][0]
    return opts


class Failure(Exception):
    pass


def run(cmd, env=None, cwd=None, shell=False, timeout=900, check=True):
    shown = cmd if shell else ' '.join(shlex.quote(c) for c in cmd)
    print('$ ' + shown, flush=True)
    p = subprocess.run(cmd, env=env, cwd=cwd, shell=shell, timeout=timeout, text=True,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out = p.stdout.strip()
    if out:
        lines = out.splitlines()
        print('\n'.join(lines if len(lines) <= 40 else lines[:5] + ['...'] + lines[-30:]))
    if check and p.returncode != 0:
        raise Failure('exit status %d: %s' % (p.returncode, shown))
    return p


def needed(path):
    out = subprocess.run(['readelf', '-d', path], stdout=subprocess.PIPE, text=True).stdout
    return [l.split('[', 1)[1].rstrip(']') for l in out.splitlines() if '(NEEDED)' in l]


def main(argv):
    o = parse_args(argv)
    src = os.path.abspath(o['source'])
    tmp = tempfile.mkdtemp(prefix='npgpe-install-')
    try:
        build, prefix, work = (os.path.join(tmp, d) for d in ('build', 'prefix', 'work'))
        os.makedirs(work)
        env = {k: v for k, v in os.environ.items()
               if not k.startswith(('PKG_CONFIG', 'LD_LIBRARY_PATH', 'LIBRARY_PATH',
                                    'C_INCLUDE_PATH', 'CPATH'))}

        # ---- 0. install, the library alone, cmocka hidden -----------------
        pc_build = os.path.join(tmp, 'pkgconfig-without-cmocka')
        os.makedirs(pc_build)
        for dep in ('eigen3', 'gsl'):
            pcdir = subprocess.run(['pkg-config', '--variable=pcfiledir', dep], env=env,
                                   stdout=subprocess.PIPE, text=True, check=True).stdout.strip()
            os.symlink(os.path.join(pcdir, dep + '.pc'), os.path.join(pc_build, dep + '.pc'))
        env_build = dict(env, PKG_CONFIG_LIBDIR=pc_build)
        if run(['pkg-config', '--exists', 'cmocka'], env=env_build, check=False).returncode == 0:
            raise Failure('cmocka is still visible to pkg-config')
        run(o['meson'] + ['setup', '--prefix', prefix, '--wrap-mode=nodownload',
                          '-Dtests=disabled', '-Dexamples=disabled', build, src], env=env_build)
        run(['ninja', '-C', build], env=env_build)
        run(o['meson'] + ['install', '-C', build, '--no-rebuild'], env=env_build)

        # ---- 1. installed files ---------------------------------------------
        pcs = glob.glob(os.path.join(prefix, '**', 'pkgconfig', 'npgpe.pc'), recursive=True)
        if len(pcs) != 1:
            raise Failure('expected one npgpe.pc under %s, found %r' % (prefix, pcs))
        pc = pcs[0]
        pc_text = open(pc).read()
        print('--- %s\n%s---' % (os.path.relpath(pc, prefix), pc_text))
        if 'eigen' in pc_text.lower():
            raise Failure('npgpe.pc mentions Eigen, an internal build dependency')
        env_pc = dict(env, PKG_CONFIG_LIBDIR=os.path.dirname(pc))

        def pkgconf(*args):
            return run(['pkg-config'] + list(args) + ['npgpe'], env=env_pc).stdout.strip()

        for what in ('--print-requires', '--print-requires-private'):
            if pkgconf(what):
                raise Failure('npgpe.pc has %s entries; it must stand alone' % what)
        libdir = pkgconf('--variable=libdir')
        includedir = pkgconf('--variable=includedir')
        headers = sorted(os.path.basename(h) for h in glob.glob(os.path.join(src, 'include', '*.h')))
        for h in headers:
            if not os.path.isfile(os.path.join(includedir, h)):
                raise Failure('public header %s not installed in %s' % (h, includedir))
        soname = None
        for name in ('libnpgpe.so', 'libnpgpe.a'):
            if not os.path.exists(os.path.join(libdir, name)):
                raise Failure('%s not installed in %s' % (name, libdir))
        real = os.path.realpath(os.path.join(libdir, 'libnpgpe.so'))
        out = subprocess.run(['readelf', '-d', real], stdout=subprocess.PIPE, text=True).stdout
        for l in out.splitlines():
            if '(SONAME)' in l:
                soname = l.split('[', 1)[1].rstrip(']')
        if not soname or not os.path.exists(os.path.join(libdir, soname)):
            raise Failure('installed libnpgpe.so lacks its SONAME link (%s)' % soname)
        cmake_files = [os.path.join(libdir, 'cmake', 'npgpe', f)
                       for f in ('npgpeConfig.cmake', 'npgpeConfigVersion.cmake')]
        for f in cmake_files:
            if not os.path.isfile(f):
                raise Failure('CMake package file %s not installed' % f)
        print('installed: %s, %s, libnpgpe.a, %s, %s' % (
            ', '.join(headers), soname, os.path.relpath(pc, prefix),
            ', '.join(os.path.relpath(f, prefix) for f in cmake_files)))

        # ---- 2. the headers alone -------------------------------------------
        cflags = shlex.split(pkgconf('--cflags'))
        probe = os.path.join(work, 'headers.c')
        with open(probe, 'w') as f:
            f.write(''.join('#include <%s>\n' % h for h in headers) + 'int main(void) { return 0; }\n')
        strict = ['-pedantic', '-Wall', '-Wextra', '-Werror', '-fsyntax-only']
        run(o['cc'] + ['-std=c99'] + strict + cflags + [probe], env=env)
        run(o['cxx'] + ['-x', 'c++', '-std=c++11'] + strict + cflags + [probe], env=env)

        cc = ' '.join(shlex.quote(c) for c in o['cc'])

        run_env = dict(env, LD_LIBRARY_PATH=libdir)

        # ---- 3. shared ------------------------------------------------------
        programs = [os.path.abspath(p) for p in o['programs']]
        for p in programs:
            exe = os.path.join(work, os.path.splitext(os.path.basename(p))[0] + '-shared')
            run('%s %s $(pkg-config --cflags --libs npgpe) -o %s'
                % (cc, shlex.quote(p), shlex.quote(exe)), env=env_pc, shell=True, cwd=work)
            if soname not in needed(exe):
                raise Failure('%s does not need %s: %r' % (exe, soname, needed(exe)))
            run([exe], env=run_env, cwd=work, timeout=600)

        # ---- 3. CMake ---------------------------------------------------------
        if shutil.which('cmake'):
            cm_build = os.path.join(work, 'cmake-build')
            run(['cmake', '-S', os.path.join(src, 'tests', 'install', 'cmake'), '-B', cm_build,
                 '-DCMAKE_PREFIX_PATH=' + prefix, '-DCMAKE_C_COMPILER=' + o['cc'][0],
                 '-DCONSUMER_SOURCE=' + programs[0]], env=env, cwd=work)
            run(['cmake', '--build', cm_build], env=env, cwd=work)
            exe = os.path.join(cm_build, 'consumer_shared')
            if soname not in needed(exe):
                raise Failure('%s does not need %s: %r' % (exe, soname, needed(exe)))
            run([exe], env=run_env, cwd=work)
            exe = os.path.join(cm_build, 'consumer_static')
            if any(n.startswith('libnpgpe') for n in needed(exe)):
                raise Failure('%s still needs a shared libnpgpe: %r' % (exe, needed(exe)))
            run([exe], env=env, cwd=work)
        else:
            print('SKIPPED CMake consumer: no cmake (Debian: apt-get install cmake)')

        # ---- 3. Fortran -------------------------------------------------------
        if o['fc']:
            fflags = pkgconf('--variable=fflags')
            flibs = pkgconf('--variable=flibs')
            if not fflags or not os.path.isfile(os.path.join(pkgconf('--variable=fmoddir'), 'npgpe.mod')):
                raise Failure('npgpe.mod not installed, or npgpe.pc lacks fflags')
            exe = os.path.join(work, 'fortran-consumer')
            run(o['fc'] + [os.path.join(src, 'bindings', 'fortran', 'tests', 'test_quadratic.f90')]
                + shlex.split(fflags) + shlex.split(flibs) + ['-o', exe], env=env, cwd=work)
            run([exe], env=run_env, cwd=work)
        else:
            print('SKIPPED Fortran consumer: no Fortran compiler')

        # ---- 3. Python --------------------------------------------------------
        pythondir = pkgconf('--variable=pythondir')
        if not os.path.isfile(os.path.join(pythondir, 'npgpe', '__init__.py')):
            raise Failure('the Python package is not installed in %s' % pythondir)
        env_py = {k: v for k, v in env.items() if not k.startswith(('NPGPE_', 'PYTHON'))}
        env_py.update(PYTHONPATH=pythondir, PYTHONDONTWRITEBYTECODE='1')
        run(['/usr/bin/python3', os.path.join(src, 'tests', 'install', 'consumer.py'), libdir],
            env=env_py, cwd=work)

        # ---- 3. man pages -----------------------------------------------------
        mandir = os.path.join(prefix, 'share', 'man')
        if not os.path.isdir(os.path.join(mandir, 'man3')):
            print('SKIPPED man pages: not installed (no doxygen)')
        elif shutil.which('man'):
            for page in ('npgpe', 'npgpe_models', 'npgpe_step', 'npgpe_quadrotor_create'):
                out = run(['man', '-M', mandir, '-P', 'cat', '3', page], env=env, cwd=work).stdout
                if 'npgpe' not in out:
                    raise Failure('man %s shows no libnpgpe text' % page)
        else:
            for page in ('npgpe.3', 'npgpe.h.3', 'npgpe_step.3'):
                if not os.path.isfile(os.path.join(mandir, 'man3', page)):
                    raise Failure('man page %s not installed' % page)

        # ---- 4. static libnpgpe, system libraries shared --------------------
        # a. with the shared library beside it, as documented in docs/install.md
        bstatic = "$(pkg-config --static --libs npgpe | sed 's/-lnpgpe/-Wl,-Bstatic -lnpgpe -Wl,-Bdynamic/')"
        for p in programs:
            exe = os.path.join(work, os.path.splitext(os.path.basename(p))[0] + '-bstatic')
            run('%s %s $(pkg-config --cflags npgpe) %s -o %s'
                % (cc, shlex.quote(p), bstatic, shlex.quote(exe)), env=env_pc, shell=True, cwd=work)
            if any(n.startswith('libnpgpe') for n in needed(exe)):
                raise Failure('%s still needs a shared libnpgpe: %r' % (exe, needed(exe)))
            run([exe], env=env, cwd=work, timeout=600)
        # b. with only libnpgpe.a visible
        for f in glob.glob(os.path.join(libdir, 'libnpgpe.so*')):
            os.remove(f)
        for p in programs:
            exe = os.path.join(work, os.path.splitext(os.path.basename(p))[0] + '-static')
            run('%s %s $(pkg-config --static --cflags --libs npgpe) -o %s'
                % (cc, shlex.quote(p), shlex.quote(exe)), env=env_pc, shell=True, cwd=work)
            if any(n.startswith('libnpgpe') for n in needed(exe)):
                raise Failure('%s still needs a shared libnpgpe: %r' % (exe, needed(exe)))
            run([exe], env=env, cwd=work, timeout=600)

        # ---- 5. fully static ------------------------------------------------
        trivial = os.path.join(work, 'trivial.c')
        with open(trivial, 'w') as f:
            f.write('int main(void) { return 0; }\n')
        libs_private = shlex.split(pkgconf('--static', '--libs-only-l'))
        can = run(o['cc'] + ['-static', trivial, '-o', os.path.join(work, 'trivial')]
                  + [l for l in libs_private if l != '-lnpgpe'], env=env, check=False)
        if can.returncode != 0:
            print('SKIPPED phase 5: this toolchain cannot link -static at all '
                  '(no libc.a, libstdc++.a or libgsl.a)')
        else:
            for p in programs:
                exe = os.path.join(work, os.path.splitext(os.path.basename(p))[0] + '-fullstatic')
                run('%s -static %s $(pkg-config --static --cflags --libs npgpe) -o %s'
                    % (cc, shlex.quote(p), shlex.quote(exe)), env=env_pc, shell=True, cwd=work)
                if needed(exe):
                    raise Failure('%s is not fully static: %r' % (exe, needed(exe)))
                run([exe], env=env, cwd=work, timeout=600)
        print('PASS: installed without cmocka; C (shared, static, fully static), CMake, Fortran and Python users built and run')
        return 0
    except (Failure, subprocess.CalledProcessError, subprocess.TimeoutExpired) as e:
        print('FAIL:', e)
        return 1
    finally:
        if os.environ.get('NPGPE_KEEP_INSTALL_TMP'):
            print('kept', tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
