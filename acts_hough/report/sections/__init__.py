"""The sections of the report, in the paper's order, each in its module: the inputs and
definitions (intro), the seeding performance of single muons and of ttbar (peaks, with
the integrated numbers of peak_numbers), the seeder's insides (inside), Table 3 (table3),
the network sizes (models), the CKF on both seeders (tracking), the ambiguity resolution
(resolved), the timing, the side-by-side table and the commands to reproduce.

Each ``add_*_section(report, ...)`` adds its text, figures, tables and side-by-side rows
to the ``acts_hough.report.build.Report`` it is given.
"""
