# The paper's experiments (Section V): Table I, Figure 2, Table II.
plot_install_dir = get_option('datadir') / 'npgpe' / 'paper' / 'plot'
paper_c_args = [
  '-DPAPER_PLOT_SOURCE_DIR="' + meson.current_source_dir() / 'plot' + '"',
  '-DPAPER_PLOT_INSTALL_DIR="' + get_option('prefix') / plot_install_dir + '"',
]
paper_common = static_library('paper_common', 'paper_common.c', 'lqr_experiment.c',
  c_args : paper_c_args,
  dependencies : [npgpe_dep, gsl, m_dep, thread_dep])
paper_deps = [npgpe_dep, gsl, m_dep, thread_dep]

paper_programs = {}
foreach prog : ['table1', 'figure2', 'table2']
  paper_programs += {prog : executable('npgpe-' + prog, prog + '.c',
    link_with : paper_common,
    dependencies : paper_deps,
    install : true)}
endforeach

install_data('plot/common.py', 'plot/table1.py', 'plot/figure2.py', 'plot/table2.py',
  install_dir : plot_install_dir)
