"""Output folders: a target the final rename cannot replace is refused up front; a failed
rename names both folders and keeps the complete output."""
import pytest


def test_an_out_on_a_mount_point_is_refused_before_any_work():
    from asyncdepth_plugin.utils.output_dir import check_out_dir
    # /proc: a mount point on every Linux; the final rename could never replace it
    with pytest.raises(FileExistsError, match=r"output '/proc' is a mount point: .*renamed "
                                              r'to it last.*give a folder inside it'):
        check_out_dir('/proc', overwrite=True)


def test_a_failed_final_rename_names_both_folders_and_keeps_the_output(tmp_path):
    from asyncdepth_plugin.utils.output_dir import begin_partial, publish_partial
    out = str(tmp_path / 'out')
    work = begin_partial(out, dict(what='test'))
    (tmp_path / 'out.partial' / 'result.txt').write_text('done')
    (tmp_path / 'out.partial' / '.result.txt.x1y2.tmp').write_text('half')
    elsewhere = str(tmp_path / 'gone' / 'out')             # a parent that does not exist
    with pytest.raises(OSError, match=rf'cannot rename the finished output {work} to '
                                      rf'{elsewhere} .*the complete output is in {work}'):
        publish_partial(work, elsewhere)
    assert sorted(p.name for p in (tmp_path / 'out.partial').iterdir()) == ['result.txt']
