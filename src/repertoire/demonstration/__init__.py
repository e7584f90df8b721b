"""What a teacher shows: scripted demonstrators, the recorder and the demonstration format."""
