"""What a teacher shows: the teachers, the recorder and the demonstration format."""
