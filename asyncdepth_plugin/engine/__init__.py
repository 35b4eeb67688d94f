from .checkpoint_match import CheckpointMatchHook, CheckpointMismatchError
from .checkpoints import AtomicCheckpointHook, checkpoint_problem, find_resumable_checkpoint
from .knobs import KNOBS, apply_knobs, find_transforms, iter_pipelines
from .launch import build_runner, parse_test_args, parse_train_args, test_main, train_main
from .model_loading import default_device, load_model
from .runner import AsyncDepthRunner
from .train_loop import ResumableIterBasedTrainLoop, ResumableSampler

__all__ = ['build_runner', 'parse_train_args', 'parse_test_args', 'train_main', 'test_main',
           'KNOBS', 'apply_knobs', 'find_transforms', 'iter_pipelines', 'AsyncDepthRunner',
           'ResumableSampler', 'ResumableIterBasedTrainLoop', 'load_model', 'default_device',
           'AtomicCheckpointHook', 'checkpoint_problem', 'find_resumable_checkpoint',
           'CheckpointMatchHook', 'CheckpointMismatchError']
