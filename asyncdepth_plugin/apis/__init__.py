from .launch import build_runner, parse_test_args, parse_train_args, test_main, train_main

__all__ = ['build_runner', 'parse_train_args', 'parse_test_args', 'train_main', 'test_main']
