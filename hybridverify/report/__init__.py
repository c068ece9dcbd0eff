"""report layer of hybridverify: the safety report of a check.

:mod:`~hybridverify.report.render` writes it (``write_report``) from the check layer's
:class:`~hybridverify.check.report_data.ReportData`; :mod:`~hybridverify.report.sections`
turn that data into blocks (:mod:`~hybridverify.report.blocks`), drawn by
:mod:`~hybridverify.report.figures`; :mod:`~hybridverify.report.html`,
:mod:`~hybridverify.report.markdown` and :mod:`~hybridverify.report.pdf` turn blocks into files.
"""
