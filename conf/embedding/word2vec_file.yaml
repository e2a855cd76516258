# @package embedding
# A vectors file of your own, read into gensim KeyedVectors. The paper's GoogleNews word2vec vectors:
#   dvc exp run -S embedding=word2vec_file -S embedding.path=/data/GoogleNews-vectors-negative300.bin.gz
backend: word2vec_file
path: null  # the file; .gz and .bz2 are read as they are
# auto | word2vec_binary | word2vec_text (a "count dimension" first line) | glove_text (no header).
# auto tells them apart from the first bytes; a format named here must agree with them.
format: auto
limit: 150000  # read the first N words only, as the authors did; null reads them all
