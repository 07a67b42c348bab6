"""Saved work, durable and shared: robots saved by the API or the lab, under an id any request accepts.

SQLite in the data directory by default, PostgreSQL when ``ROBOLAB_DATABASE_URL`` is set
(:mod:`.database`); saved robots (:mod:`.robots`); exercises and their answers (:mod:`.exercises`). The models know no storage; the API and the lab both
go through this package.
"""
from server.storage.exercises import (
                                      Exercise,
                                      ExerciseFull,
                                      ExerciseStore,
                                      ExerciseTooLarge,
                                      StudentResult,
                                      UnknownExercise,
                                      default_exercise_store,
)
from server.storage.robots import (
                                   NotOwner,
                                   QuotaExceeded,
                                   RobotStore,
                                   RobotTooLarge,
                                   SavedRobot,
                                   StorageError,
                                   default_store,
                                   delete_robot,
                                   is_saved_id,
                                   load_robot,
                                   save_robot,
                                   use_store,
)

__all__ = ["Exercise", "ExerciseFull", "ExerciseStore", "ExerciseTooLarge", "StudentResult", "UnknownExercise",
           "default_exercise_store",
           "NotOwner", "QuotaExceeded", "RobotStore", "RobotTooLarge", "SavedRobot", "StorageError",
           "default_store", "delete_robot", "is_saved_id", "load_robot", "save_robot", "use_store"]
